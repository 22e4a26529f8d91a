"""File formats: plan.json (plan_json.py), its motion block (motion_block.py) and controller block
(controller.py), MCAP with JSON messages (mcap_json.py), YAML files with located errors (yaml_io.py).
They may use kinematics, scene and check, never model, plan, motion, sim or app.

Nothing is imported here."""
__all__ = ['plan_json', 'motion_block', 'controller', 'mcap_json', 'yaml_io']
