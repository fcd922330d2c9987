"""GrainLearning's iterative Bayesian filter as a baseline for `rocklab calibrate` (issue 28).

:mod:`.baseline` (rocklab's interpreter) holds the comparison: the tiny twin, rocklab's run, the
evaluation server GrainLearning's driver calls, and the report; :mod:`.gl_driver` runs inside a
virtual environment of its own (GrainLearning 2.0.5 needs numpy < 2, rocklab numpy 2.4).
"""
