"""Tube structure: materials, tube sections and their moment–curvature curves, the
elastic–plastic hinge law and the plastic zone inside an element.

Data flow: :mod:`~mjgear.structure.materials` (stress–strain laws) and
:mod:`~mjgear.structure.library` (the shipped materials) → :mod:`~mjgear.structure.section`
(M(κ) by Cozzone's method or fibre integration) → :mod:`~mjgear.structure.plastic_zone`
(an element's plastic rotation under a moment gradient) → :mod:`~mjgear.structure.hinge`
(the hinge law the drop's callback runs). Imports: :mod:`mjgear.kernels` and the top-level
helpers only.
"""
