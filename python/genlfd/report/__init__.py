"""Reports: plots (PNG, drawn with OpenCV), text tables of results, and the simulated run's report folder."""
