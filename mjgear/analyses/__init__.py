"""Analyses beside the drop, on the same models: pushover curves
(:mod:`~mjgear.analyses.pushover`), member drops (:mod:`~mjgear.analyses.member_drop`),
the strain they read (:mod:`~mjgear.analyses.strain_reading`), the verification suite
(:mod:`~mjgear.analyses.verification`) and the elastic–plastic elastica it checks against
(:mod:`~mjgear.analyses.elastica`). Imports: :mod:`mjgear.simulation` and below.
"""
