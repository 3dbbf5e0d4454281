"""Everything of the tutor that reaches into viser's private API (viser 1.1.1, pinned in
pyproject.toml; ``tests/test_wire.py`` and ``tests/test_security.py`` pin what it relies
on). Every other module of :mod:`jacobian_tutor.app` uses viser's public API only
(``tests/test_app_layout.py`` checks it).

- :mod:`.wire`: cheap writes of already-diffed values (the per-frame hot path), shared
  arrays for per-client meshes, and :func:`~.wire.frame_queued` (the back-pressure probe);
- :mod:`.serve`: the one patch of viser's websockets ``serve`` call (the guard's hooks and
  ``SO_REUSEPORT``), applied once;
- :mod:`.guard`: the frame limit, Origin check, budget before joining and drag fast path;
- :mod:`.handlers`: only the inbound messages the tutor uses keep a handler;
- :mod:`.scene_gate`: in a class, the shared scene (viser's broadcast buffer) reaches a
  connection only once it is admitted;
- :mod:`.gizmo`: what the fast path does for a drag in place of viser's handler;
- :mod:`.keys`: the page's key script (slider keys never turn the camera), and
  :func:`~.keys.run_script` for the join form's script (:mod:`app.classroom.page`).
"""
