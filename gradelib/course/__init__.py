"""Course tooling: building the lessons and the site, the student copies, grading, and what students install.

Only in the repository: the student wheel leaves this package out (:mod:`gradelib.course.bundle`), and no
teaching module imports it. Bottom to top: ``build`` (execute the lessons, render the site, write
``figures/``; ``python -m gradelib.course build | site | refresh``), ``markers`` (solution and answer markers,
cells a copy leaves out), ``assignments`` (nbgrader: the course directory, the one release path, collecting and
grading; ``python -m gradelib.course.assignments``), ``runner`` and ``scoring`` (a submission run in a fresh
process, its checks judged outside it), ``gradebook`` (exports, feedback, formgrader) and ``bundle``
(``python -m gradelib.course.bundle``). Lesson 00 describes the student workflow.
"""
