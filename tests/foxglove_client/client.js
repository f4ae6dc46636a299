// The independent Foxglove client of tests/test_live_view.py: the official
// @foxglove/ws-protocol client over a `ws` WebSocket (subprotocol foxglove.sdk.v1, the only
// one foxglove-sdk accepts), each message decoded with @foxglove/rosmsg2-serialization from
// the channel's ros2msg schema (parsed by @foxglove/rosmsg).
//
//   node client.js URL OUT.json
//
// It subscribes to every channel it is advertised, asks for every parameter, and, when the
// server closes the connection (the run is over), writes what it received to OUT.json:
// {channels: {topic: {schemaName, encoding, schemaEncoding}}, messages: {topic: [{logTime,
// value}]}, times: [server times], parameters: [{name, value, type}]}.
'use strict';
const fs = require('fs');
const WebSocket = require('ws');
const { FoxgloveClient } = require('@foxglove/ws-protocol');
const { parse } = require('@foxglove/rosmsg');
const { MessageReader } = require('@foxglove/rosmsg2-serialization');

const [url, out] = process.argv.slice(2);
if (!url || !out) {
  console.error('usage: node client.js URL OUT.json');
  process.exit(2);
}

// JSON-safe values: typed arrays as arrays, 64-bit integers as decimal strings
function plain(value) {
  if (typeof value === 'bigint') return value.toString();
  if (ArrayBuffer.isView(value)) return Array.from(value, plain);
  if (Array.isArray(value)) return value.map(plain);
  if (value !== null && typeof value === 'object') {
    const result = {};
    for (const [key, item] of Object.entries(value)) result[key] = plain(item);
    return result;
  }
  return value;
}

const ws = new WebSocket(url, ['foxglove.sdk.v1']);
const client = new FoxgloveClient({ ws });
const channels = {};        // channel id -> {topic, reader}
const bySubscription = {};  // subscription id -> channel id
const result = { channels: {}, messages: {}, times: [], parameters: [], errors: [] };

client.on('open', () => console.log('client: connected'));
client.on('error', (error) => result.errors.push(String(error && error.message || error)));
client.on('advertise', (advertised) => {
  for (const channel of advertised) {
    let reader = null;
    try {
      reader = new MessageReader(parse(channel.schema, { ros2: true }));
    } catch (error) {
      result.errors.push(`${channel.topic}: schema: ${error.message}`);
    }
    channels[channel.id] = { topic: channel.topic, reader };
    result.channels[channel.topic] = { schemaName: channel.schemaName,
      encoding: channel.encoding, schemaEncoding: channel.schemaEncoding };
    result.messages[channel.topic] = [];
    bySubscription[client.subscribe(channel.id)] = channel.id;
  }
  console.log(`client: subscribed to ${Object.keys(channels).length} channels`);
  client.getParameters([], 'all');
});
client.on('message', ({ subscriptionId, timestamp, data }) => {
  const channel = channels[bySubscription[subscriptionId]];
  if (!channel || !channel.reader) return;
  try {
    const value = channel.reader.readMessage(data);
    result.messages[channel.topic].push({ logTime: timestamp.toString(), value: plain(value) });
  } catch (error) {
    result.errors.push(`${channel.topic}: decode: ${error.message}`);
  }
});
client.on('time', ({ timestamp }) => result.times.push(timestamp.toString()));
client.on('parameterValues', ({ parameters }) => {
  result.parameters = plain(parameters);
});
client.on('close', () => {
  fs.writeFileSync(out, JSON.stringify(result));
  const total = Object.values(result.messages).reduce((n, list) => n + list.length, 0);
  console.log(`client: closed; ${total} messages written to ${out}`);
  process.exit(0);
});
