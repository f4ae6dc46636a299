"""The live viewer's listener rules, without a server: a message sent once for the whole run
(/tf_static) is sent again to a client that subscribes after it went out, and only then."""

from types import SimpleNamespace

from apcs_viewer.live import _Listener


def subscribe(listener, client, channel, topic):
    listener.on_subscribe(SimpleNamespace(id=client), SimpleNamespace(id=channel, topic=topic))


def test_a_subscriber_after_the_static_frames_went_out_gets_them_again_once():
    listener = _Listener({})
    subscribe(listener, 1, 7, '/tf_static')         # before the send: it gets the one message
    assert listener.late() == set()
    listener.latched('/tf_static')
    assert listener.late() == set()
    subscribe(listener, 2, 7, '/tf_static')         # after it: to be sent again
    subscribe(listener, 2, 3, '/tf')                # not a latched topic
    assert listener.late() == {'/tf_static'}
    assert listener.late() == set()                 # once per late subscription
    subscribe(listener, 3, 7, '/tf_static')
    assert listener.late() == {'/tf_static'}


def test_subscriptions_are_counted_per_channel_now_and_ever():
    listener = _Listener({})
    subscribe(listener, 1, 7, '/tf_static')
    subscribe(listener, 1, 3, '/tf')
    listener.on_unsubscribe(SimpleNamespace(id=1), SimpleNamespace(id=3, topic='/tf'))
    assert listener.subscribed() == (1, 2)
