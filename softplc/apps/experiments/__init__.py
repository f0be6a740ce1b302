"""Experiments: the open-loop velocity sweep (`open_loop`), the chapter 7 controller comparison
(`chapter7`, its `chapter7_protocol` and `chapter7_report`), the seed 002 PID step experiment
(`seed002`, its `seed002_protocol` and `seed002_report`), what the suites share (`common`) and
trace metrics (`metrics`)."""
