"""``python -m gradelib.sim``: regenerate ``data/convex_parts.npz`` (:func:`gradelib.sim.scene.write_course_parts`)."""

from .scene import write_course_parts

print(f"written: {write_course_parts()}")
