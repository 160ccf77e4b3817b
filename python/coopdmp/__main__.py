import sys

from coopdmp.cli import main

sys.exit(main())
