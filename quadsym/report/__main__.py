"""``python -m quadsym.report.demo_report`` writes the demo report."""

from quadsym.report.demo_report import main

raise SystemExit(main())
