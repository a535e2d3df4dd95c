"""``python cli.py ...`` runs the symdyn command line (the app lives in the package symdyn/cli/)."""
from symdyn.cli import main

if __name__ == "__main__":
    main()
