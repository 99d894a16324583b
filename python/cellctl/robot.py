"""The robot controller over HSES (:class:`Client`) or the NX100's Ethernet Server
(:class:`EsClient`), and an emulated controller to drive them (``Emulator(protocol="es")``
serves both over one controller state).

>>> from cellctl import robot
>>> with robot.Emulator(servo_on=True) as emu:
...     c = emu.client()
...     c.write_var("D5", 123)
...     c.move_cartesian([430, 0, 300, 180, 0, 0], speed_mm_s=100)

Refusals, timeouts and bad replies raise :class:`cellctl.RobotError` with the status and added-status
codes and their meanings.
"""

from ._native import Client, Emulator, EsClient, RobotError

__all__ = ["Client", "Emulator", "EsClient", "RobotError"]
