"""Bagnold continuum of the tube, Eqs. (4)-(7): closure, calibration to MD, linear stability, finite-volume solver."""
