"""Distilling a model-based teacher into an ECO policy: the clock-locked MPC teacher
(:mod:`~rl_bridge.distill.teacher`), labels in the ECO action space (:mod:`~rl_bridge.distill.labels`),
labelled bench episodes (:mod:`~rl_bridge.distill.rollout`), data sets and the DAgger mixture
(:mod:`~rl_bridge.distill.dataset`), behaviour cloning (:mod:`~rl_bridge.distill.bc`) and the
resumable run behind ``eco-mpc distill`` (:mod:`~rl_bridge.distill.pipeline`, :mod:`~rl_bridge.distill.cli`).
"""
