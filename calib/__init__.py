"""calib: calibrate DEM models of sand and soil against lab tests with real LIGGGHTS."""

__version__ = "0.1.0"
