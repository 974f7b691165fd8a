"""``python -m standup``: the command-line interface."""

from standup.cli import main

raise SystemExit(main())
