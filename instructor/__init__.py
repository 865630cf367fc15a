"""The instructor's side of the course: hidden check cases. Never in the student wheel or the site.

``instructor/hidden/lessonNN.py`` holds lesson NN's hidden cases; :mod:`gradelib.course.assignments`
injects them into nbgrader's hidden-test regions of the source notebooks and the trusted scorer
(:mod:`gradelib.course.scoring`) judges submissions on them, outside the student's kernel.
"""
