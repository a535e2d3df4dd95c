"""``python cli.py ...`` runs the symdyn command line (the app lives in symdyn/cli.py)."""
from symdyn.cli import main

if __name__ == "__main__":
    main()
