import sys

from robokin.cli.main import main

sys.exit(main())
