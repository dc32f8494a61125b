"""The camera route: front-view images of the column, as the experiment takes them (paper §II, Figs. 3, 4).

- which samples of a particle run are stored as camera frames: :mod:`lfo.core.frame_window` (beside the run
  files, since the particle engine writes them);
- :mod:`lfo.camera.render`: those frames drawn as a camera sees them through the front wall;
- :mod:`lfo.camera.read`: streaming readers of videos, multi-page TIFFs and image folders;
- :mod:`lfo.camera.profile`: per-frame density profile, plate edge, z_CM, written as a run file.
"""
