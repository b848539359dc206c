"""Subcommands of the ``pgswarm`` CLI: one module each, with ``register(subparsers)``.

``register`` adds a subparser and sets ``func`` (``func(args) -> int`` exit code). Modules import
heavy dependencies inside ``func`` so that ``pgswarm --help`` stays fast.
"""
