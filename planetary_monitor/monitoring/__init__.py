"""Condition monitoring (ROS-free): the pipeline that windows the data and runs the checks,
the offline analysis of bags, reports and figures.

- :mod:`.config`: ``PipelineConfig`` (every parameter) and the status names;
- :mod:`.baseline`: the healthy baseline per speed bin;
- :mod:`.window`: the frozen ``Window`` computed once per analysis window;
- :mod:`.checks`: one small object per check, composed in tuples;
- :mod:`.alarms`: persistence and hysteresis of the published levels;
- :mod:`.pipeline`: buffering, windowing, running the checks;
- :mod:`.offline`, :mod:`.report`, :mod:`.figures`: bags analysed offline, reports, plots.
"""
