"""rocklab: a virtual rock-mechanics laboratory.

A 2D bonded-particle discrete element engine implementing PFC's linear contact and linear
parallel-bond models (Potyondy & Cundall 2004), lab tests (UCS, Brazilian, triaxial) as
plugins, studies, analyses and calibration.
"""
__version__ = "0.1.0"
