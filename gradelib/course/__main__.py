"""``python -m gradelib.course build | site [FOLDER] | refresh [NOTEBOOK ...]``: see :mod:`gradelib.course.build`."""

import sys

from .build import main

sys.exit(main())
