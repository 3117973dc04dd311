"""The gear's description and its discretization.

:mod:`~mjgear.gear.design` (the 18-variable parametric design), :mod:`~mjgear.gear.deck`
(the user's own gear, and the parametric design's deck), :mod:`~mjgear.gear.axis` (member
axes from straights and bends), :mod:`~mjgear.gear.supports` (member rigs' boundary
conditions) → :mod:`~mjgear.gear.geometry` (members cut into elements, hinges and bodies;
``ModelSettings``) → :mod:`~mjgear.gear.edge_sections` (the sections at element edges).
Imports: :mod:`mjgear.structure` and the top-level helpers.
"""
