"""Certification by analysis (FAR/CS 27.725, 27.727, 27.501): the cases, their rules and
the verdicts (:mod:`~mjgear.certify.certification`), and the verdicts under mesh refinement
(:mod:`~mjgear.certify.mesh_check`). Imports: :mod:`mjgear.analyses` and below.
"""
