"""Fleet re-analysis: many bags through the ``analyze-bag`` pipeline, tables and a report.

- :mod:`~planetary_monitor.fleet.discovery`: the bags under the paths given;
- :mod:`~planetary_monitor.fleet.task`: one bag, one task (ROS-free, Dask-free): the very
  :func:`~planetary_monitor.monitoring.offline.analyze_bag` run, reduced to table rows and
  the bag's figures;
- :mod:`~planetary_monitor.fleet.tables`: ``windows.parquet``, ``bags.parquet``,
  ``summary.json``;
- :mod:`~planetary_monitor.fleet.html_report`: the static ``index.html``;
- :mod:`~planetary_monitor.fleet.distributed`: the tasks on ``dask.distributed`` (imported
  only by ``analyze-fleet``; nothing else in the package imports Dask).
"""
