"""What people look at: plots (:mod:`~mjgear.present.plots`), drawings of the design
(:mod:`~mjgear.present.drawing`), rendering and animation (:mod:`~mjgear.present.render`,
:mod:`~mjgear.present.animation`), a drop's report on disk (:mod:`~mjgear.present.report`)
and a certification's (:mod:`~mjgear.present.certification_report`). Imports: any floor
below; nothing below imports it.
"""
