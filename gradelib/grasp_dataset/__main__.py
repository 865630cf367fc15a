"""``python -m gradelib.grasp_dataset build OUT ...``: see :func:`gradelib.grasp_dataset.build.main`."""

import sys

from .build import main

sys.exit(main())
