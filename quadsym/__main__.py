"""``python -m quadsym`` runs the command-line interface."""

from quadsym.cli.main import main

raise SystemExit(main())
