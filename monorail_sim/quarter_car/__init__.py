"""The quarter car of thesis chapter 5 (the rig): its parameters, road, model and loop.

:mod:`~monorail_sim.quarter_car.params` (Table 5.1), :mod:`~monorail_sim.quarter_car.road`
(Fig. 5.3, Sec. 5.4), :mod:`~monorail_sim.quarter_car.model` (the two-mass model) and
:mod:`~monorail_sim.quarter_car.loop` (the controller in closed loop: the model protocol of
:mod:`monorail_sim.model`). Nothing is imported here, so that reading the parameters (a
scenario's validation) loads no model.
"""
