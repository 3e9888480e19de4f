"""``python -m wheeljump.cli``: the same as the ``wheeljump`` command."""

from wheeljump.cli import main

if __name__ == "__main__":
    main()
