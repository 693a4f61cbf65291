"""python -m rotation_client: the ``rotation`` command line."""

from .cli import main

raise SystemExit(main())
