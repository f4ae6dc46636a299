"""Fast DDS profiles for runs that span several hosts.

The default is the shipped loopback-only profile (``environment.loopback_profile``). For a
multi-host run every host gets a profile of its own, made by :func:`multihost_profile` (or the
command ``apcs-dds-profile``): UDPv4 only (no shared memory, which would bypass the network on
one machine), bound to the host's own address, unicast discovery with the listed peers as
initial peers, no multicast. Select it with ``APCS_DDS_PROFILE=/path/profile.xml`` and
``ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT`` (so that the RMW leaves the profile's
discovery settings alone).
"""

from __future__ import annotations

import argparse
import ipaddress
import sys
from xml.sax.saxutils import quoteattr

from .cliargs import entry_point, output_file
from .errors import ConfigurationError


BROADCAST = ipaddress.IPv4Address('255.255.255.255')


def _address(text: str) -> str:
    try:
        address = ipaddress.IPv4Address(text.strip())
    except ipaddress.AddressValueError:
        raise ConfigurationError(f'{text!r} is not an IPv4 address') from None
    if address.is_multicast or address.is_unspecified or address == BROADCAST:
        raise ConfigurationError(f'{text!r} is not the unicast address of a host')
    return str(address)


def _address_argument(text: str) -> str:
    try:
        return _address(text)
    except ConfigurationError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _addresses_argument(text: str) -> list[str]:
    return [_address_argument(part) for part in text.split(',')]


def multihost_profile(own_address: str, peers: list[str], max_participants: int = 32) -> str:
    """The XML of a Fast DDS profile for the host at ``own_address`` talking to ``peers``."""
    own = _address(own_address)
    hosts = [own] + [p for p in (_address(p) for p in peers) if p != own]
    peer_locators = '\n'.join(
        f'            <locator><udpv4><address>{h}</address></udpv4></locator>' for h in hosts)
    return f'''<?xml version="1.0" encoding="UTF-8" ?>
<!-- apcs multi-host profile for {own}: UDPv4 on {own} only, unicast discovery with
     {", ".join(hosts)}, no multicast, no shared memory. Made by apcs-dds-profile. -->
<dds xmlns="http://www.eprosima.com">
  <profiles xmlns="http://www.eprosima.com">
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp_hosts</transport_id>
        <type>UDPv4</type>
        <interfaces>
          <allowlist>
            <interface name={quoteattr(own)} netmask_filter="OFF"/>
          </allowlist>
        </interfaces>
        <maxInitialPeersRange>{int(max_participants)}</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="apcs_multihost_participant" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>udp_hosts</transport_id>
        </userTransports>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>{own}</address></udpv4></locator>
        </defaultUnicastLocatorList>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SIMPLE</discoveryProtocol>
          </discovery_config>
          <avoid_builtin_multicast>true</avoid_builtin_multicast>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>{own}</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
{peer_locators}
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
'''


@entry_point('apcs-dds-profile')
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='apcs-dds-profile',
                                     description='write a multi-host Fast DDS profile')
    parser.add_argument('--address', required=True, type=_address_argument,
                        help="this host's IPv4 address")
    parser.add_argument('--peers', required=True, type=_addresses_argument,
                        help='comma-separated addresses of all hosts')
    parser.add_argument('--output', type=output_file('.xml'),
                        help='file to write, .xml (default: standard output)')
    args = parser.parse_args(argv)
    try:
        text = multihost_profile(args.address, args.peers)
    except ConfigurationError as exc:
        print(f'apcs-dds-profile: error: {exc}', file=sys.stderr)
        return 2
    if args.output:
        try:
            args.output.write_text(text, encoding='utf-8')
        except OSError as exc:
            print(f'apcs-dds-profile: error: {args.output}: {exc.strerror or exc}',
                  file=sys.stderr)
            return 2
    else:
        sys.stdout.write(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
