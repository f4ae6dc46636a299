"""Logging a diagnostic's text at its level through a node's rclpy logger."""

from __future__ import annotations


def log_at(logger, level: str, text: str) -> None:
    """``logger.info``, ``warning`` or ``error`` for a diagnostic level 'OK', 'WARN' or
    'ERROR' (anything else: error). One call site per severity: rclpy refuses a severity
    change at the same call site."""
    if level == 'OK':
        logger.info(text)
    elif level == 'WARN':
        logger.warning(text)
    else:
        logger.error(text)
