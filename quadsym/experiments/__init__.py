"""Experiments flown in simulation: Section 8 of the paper beside its numbers, and the fault
catalogue, each case with its promise.

May import every room below it (``common`` … ``outputs``); not ``quadsym.verify``, ``report`` or
``cli``.
"""
