"""``python -m auvtrack``: the same as the ``auvtrack`` command."""

from .presentation.cli import main

if __name__ == "__main__":
    main()
