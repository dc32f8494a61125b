"""The application on top of the routes: the `lfo` command, the main job's routes, compare,
sweeps and figures."""
