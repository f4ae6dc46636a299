"""apcs_viewer: a run watched live in Foxglove (a foxglove-sdk WebSocket server), docs/LIVE.md."""
