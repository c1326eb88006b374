"""Capture of a tumbling target (issue 29): the target's torque-free motion, the chaser–target model, the contact
impulse, and the braking of the stack after the grasp. See each module's docstring; nothing heavy is imported here.
"""
