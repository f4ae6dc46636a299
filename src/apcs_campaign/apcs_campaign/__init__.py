"""Campaigns: many runs of one system over sampled parameters, and their statistics.

``spec`` reads and checks a campaign file, ``sampling`` draws the samples, ``apply`` turns a
sample into a system to run, ``run`` runs it on the in-process engine and computes its
metrics (``metrics``), ``execute`` runs a campaign on Dask (or in this process) with results
that are never lost, ``report`` writes the statistics against the budgets, ``cli`` is
``apcs-campaign``. docs/CAMPAIGN.md is the user's guide.
"""
