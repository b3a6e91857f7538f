"""The command line's subcommands, one module each (``cslam-sim <command>``): each
``register(subparsers)`` adds its parser and only parses, calls the library and saves.
``cli.py`` imports them when it builds the parser."""
