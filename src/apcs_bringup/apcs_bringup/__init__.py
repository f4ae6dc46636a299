"""Bring-up of an apcs system: ``apcs-launch`` starts the nodes of a system description as
processes (or composed in one process) with the loopback-only DDS environment; the scenario
node publishes timed commands and disturbances in lock-step."""
