"""The learned L2 interaction monitor's model: a tiny CNN on the global + wrist camera frames.

* :mod:`.frames` — render the cameras of a running env into :class:`~roboassist_vla.safety.Frames`
  and judge them with any L2 backend (the glue a camera-based monitor needs in the sim loop);
* :mod:`.dataset` — the frame dataset: splits by seed, the stored layout (the episodes, handover
  runs with randomised surgeon motions labelled by the geometric monitor, are recorded by
  :mod:`roboassist_vla.eval.interaction_frames`);
* :mod:`.model` — the CNN and its input encoding;
* :mod:`.training` — deterministic training, evaluation, the weights file;
* :mod:`.monitor` — :class:`~.monitor.LearnedMonitor`, the CNN behind the safety layer's L2 monitor
  interface (``--monitor=learned``).

Imports are per module (torch and MuJoCo load only where used).
"""

DEFAULT_CAMERAS = ("global", "right_wrist")  # the ZED 2i and the handing (primary, right) arm's wrist
