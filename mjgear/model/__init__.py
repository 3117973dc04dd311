"""The generated MuJoCo models: the gear's drop and pushover scenes and the member rigs,
filled into the MJCF templates (:mod:`~mjgear.model.mjcf`), and their hinges' frequencies
(:mod:`~mjgear.model.modes`). Imports: :mod:`mjgear.gear`, :mod:`mjgear.structure`.
"""
