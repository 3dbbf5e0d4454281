"""The jacobian-tutor browser app: viser server, per-student sessions, one generic renderer.

Only this package imports viser; lessons (:mod:`lessons`) stay pure backends.
"""
