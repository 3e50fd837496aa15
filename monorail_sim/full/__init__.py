"""The full 38-DOF vehicle: the MuJoCo model with its engine plugins, in closed loop.

:mod:`~monorail_sim.full.cosim` (:class:`~monorail_sim.full.cosim.CoSimulation`, the model
protocol of :mod:`monorail_sim.model`) and :mod:`~monorail_sim.full.channels` (its recorded
channels, derived from the model). Nothing is imported here.
"""
