"""``python -m sdrl_bench.cli``: the same as the ``sdrl-bench`` console script."""

import sys

from sdrl_bench.cli.main import main

sys.exit(main())
