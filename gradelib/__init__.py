"""gradelib: the tested code behind the robot grasping and manipulation course.

Each module is one concept and says in its docstring which lesson teaches it.

=====================  ===========================================  =========
module                 concept                                      lesson
=====================  ===========================================  =========
``validation``         argument checks, named errors, work bounds    all
``shipped_data``       where the shipped data lives; lab grasps      05-11
``geometry``           cross matrix, wrench, contact frames          01
``closure``            cone edges, form/force closure LPs            01-03
``planar``             graphical planar method (CoR regions)         02-03
``socp``               grasp map, SOCP grasp-force optimisation      04
``phys101``            ramp data: real layout, synthetic scenes      05
``physics``            physics net and baseline (TensorFlow, lazy)   05
``stats``              intervals, AUCs, bootstraps, paired tests     05-12
``metrics``            Ferrari-Canny, grasp matrix, gravity, robust  06
``lab_report``         the lab report's QP, its real lifts scored    06-07
``planning``           objects, mesh and point-cloud candidates      07-08
``control``            impedance/admittance/force/hybrid control     09
``slip``               tactile slip detection, grip-force control    09
``servo``              interaction matrix, IBVS, PBVS                10
``sim``                MuJoCo grasp-and-lift trials, reality gap     11
``bandits``            sample allocation: Thompson, pruning          12
``grasp_dataset``      grasp dataset on Dask: shards, manifest       12
``gqcnn``              depth crops, GQ-CNN (TensorFlow, lazy)        12
``plotting``           course style, ``save_figure`` to figures/     all
``widgets``            interactive views (ipywidgets)                03-05
``views3d``            3-D views (plotly): cones, wrench spaces      01-11
``checks``             exercise checks (one module per lesson)       01-12
``course``             build, release, grading, bundle (repository)  00
=====================  ===========================================  =========

Packages: ``stats`` (``intervals``, ``auc``, ``ranks``, ``paired``), ``sim`` (``scene``, ``engine``, ``trial``,
``study``), ``grasp_dataset`` (``objects``, ``shard``, ``store``, ``build``), ``checks`` (``framework``, one module
per lesson, ``quizzes``) and ``course`` (``build``, ``markers``, ``assignments``, ``scoring``, ``runner``,
``gradebook``, ``bundle``; left out of the student wheel).

Conventions (lesson 00): forces act on the object, normals point into it, a wrench is
(force, torque) about the object-frame origin, SI units.
"""

__version__ = "0.1.0"
