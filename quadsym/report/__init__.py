"""The demo report (``out/report.md``): gains, roots, certificate, Section 8, export, faults, errata.

May import every room below it and ``quadsym.verify``; only ``quadsym.cli`` sits above it.
"""
