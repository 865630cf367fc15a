"""Knowledge checks (multiple choice) of every lesson: self-checks, answers stored locally as salted hashes.

They count for no points: the nbgrader release keeps them as locked self-check cells (a student can
recover a hash's answer from the few options, which is fine for practice and why they are not graded).
"""

from __future__ import annotations

import hashlib

from .framework import NOT_ATTEMPTED, CheckResult

QUIZZES = {
    "01.1": ("What is tau_z of the force f = (0, -1) applied at p = (1, 0)?",
             {"a": "+1", "b": "-1", "c": "0"},
             "tau = p x f = p_x f_y - p_y f_x = 1 * (-1) - 0 * 0 = -1: a downward push right of the origin turns the object clockwise."),
    "01.2": ("An inscribed 4-edge pyramid with mu = 1 guarantees how much friction in every tangential direction?",
             {"a": "1", "b": "cos(pi/4), about 0.71", "c": "1 / cos(pi/4), about 1.41"},
             "The pyramid's cross-section is the square inscribed in the unit disc; midway between two edges its side is at distance cos(pi/4): a 29% loss."),
    "02.1": ("A grasp is in force closure. Is it in form closure?",
             {"a": "always", "b": "not necessarily", "c": "never"},
             "Form closure implies force closure, not the converse: two fingers with friction can be force closure, while planar form closure needs at least 4 contacts."),
    "02.2": ("Why does the form-closure LP ask for k >= 1 rather than k > 0?",
             {"a": "LP solvers need closed constraints, and scaling k makes k >= 1 equivalent to k > 0",
              "b": "k >= 1 is a stricter notion of closure than k > 0",
              "c": "it replaces the rank test"},
             "If F k = 0 with k > 0 then F (t k) = 0 for every t > 0, so some multiple has k >= 1; the rank test is still needed."),
    "03.1": ("Can two hard point contacts with large friction hold a 3-D object in force closure?",
             {"a": "yes, if they are antipodal", "b": "never", "c": "only if mu > 1"},
             "Every contact force meets the line through the two contacts, so no torque about that line can be resisted. Soft fingers (torsional friction) fix this."),
    "02.3": ("Which single finger can be taken away from the homework's triangle, leaving it in form closure?",
             {"a": "finger 2, or finger 5", "b": "finger 3, or finger 4", "c": "finger 1 only", "d": "any one of the five"},
             "Draw the feasible centres of rotation of each four-finger subset (lesson 02, section 5): a subset is in form closure exactly "
             "when no + centre, no - centre and no translation survives. Without finger 1 nothing pushes in +x; fingers 3 and 4 push "
             "along the same direction, so each is needed for its moment."),
    "03.2": ("The square of figure 2 is force closure exactly when mu > mu_min. What is the verdict at mu = mu_min exactly?",
             {"a": "force closure", "b": "not force closure", "c": "it depends on the solver"},
             "At the threshold the only balancing combination has a zero coefficient on one cone edge: a boundary case, not closure (closure is strict)."),
    "03.3": ("Homework problem 1 (vi): the minimum friction coefficient at f_1 of the square of figure 2, and its value at c = 1/4, h = 1/2?",
             {"a": "h / c, so 2", "b": "c / h, so 1/2", "c": "c / (2 h), so 1/4", "d": "arctan(c / h), about 0.46"},
             "Write the four wrench columns (two cone edges of f_1, w_2, w_3), solve the null vector row by row (x, y, moment), and ask "
             "when all its coefficients can be positive; geometrically, f_1 must push through the point where the lines of f_2 and f_3 "
             "meet. The coefficient is a ratio of lengths, not an angle."),
    "04.1": ("Why introduce the epigraph variable s with ||f_i|| <= s?",
             {"a": "to turn the max-norm objective into a linear objective with second-order cone constraints",
              "b": "to make the problem a linear program",
              "c": "to enforce the friction cones"},
             "min max_i ||f_i|| equals min s subject to ||f_i|| <= s: a linear objective and M more second-order cones."),
    "04.2": ("The precomputed unit-wrench combination f(w) = sum (w_j)+ f_j^+ + (w_j)- f_j^- is...",
             {"a": "optimal", "b": "admissible (balances w inside the cones) but generally suboptimal", "c": "generally infeasible"},
             "A non-negative combination of admissible solutions is admissible (linear equilibrium, convex cones, pushing normals). It is exact on the axes (w a multiple of one unit wrench), never below the optimum, and off the axes its largest force grows like a weighted l1 norm of w, above the optimum (lesson 04, section 7)."),
    "05.1": ("A clip at 10 degrees has acceleration label 0. What do we learn about that object's mu?",
             {"a": "mu = 0", "b": "mu >= tan(10 deg), only a lower bound", "c": "mu = tan(10 deg) exactly"},
             "Static friction holds the object whenever mu >= tan(theta): a zero label bounds mu from below and says nothing more."),
    "05.2": ("Why does the physics net extrapolate to an unseen incline angle better than the baseline?",
             {"a": "it has more parameters", "b": "the law a = g (sin theta - mu cos theta) is built in, so only mu must be recognised",
              "c": "it was trained on that angle"},
             "The baseline must learn how a depends on theta from two angles and extrapolates a guess; the physics net knows the dependence."),
    "05.3": ("Homework problem 3 (v): which change makes every learned mu_i non-negative?",
             {"a": "the softmax on p_class", "b": "the clamp max(0, .) of the law layer",
              "c": "weight decay (an L2 penalty) on the mu kernel",
              "d": "a constraint on the mu kernel (Keras NonNeg), or mu_i = softplus(w_i)"},
             "Follow where each change acts (on the p_i, on the acceleration, or on the mu_i themselves) and whether it only "
             "discourages a negative mu_i or rules it out; mu = sum_i p_i mu_i (lesson 05, section 8 trains the variant that rules it out)."),
    "09.1": ("Why use impedance control rather than pure position control for contact tasks?",
             {"a": "it is faster",
              "b": "it sets how force responds to position error, so contact forces stay bounded when the environment is not where the model says",
              "c": "it needs no force sensor ever"},
             "A stiff position loop turns a 1 mm error against a stiff wall into a huge force; impedance control chooses the stiffness K_d."),
    "09.2": ("Impedance control with K_d = 500 N/m has its set point 10 mm inside a wall of stiffness 5000 N/m. The steady force is about",
             {"a": "5 N", "b": "4.5 N", "c": "50 N"},
             "Springs in series: 500 * 5000 / 5500 * 0.01 = 4.55 N."),
    "10.1": ("What does the image Jacobian (interaction matrix) relate?",
             {"a": "joint velocities to end-effector velocities", "b": "the camera twist to the velocity of image features",
              "c": "pixel coordinates to normalised coordinates"},
             "sdot = L (v, omega): feature velocities from the camera's linear and angular velocity (and the point depth)."),
    "10.2": ("Asked to rotate 180 degrees about its optical axis, IBVS with the current interaction matrix...",
             {"a": "rotates in place", "b": "retreats along the optical axis instead of rotating", "c": "rotates the wrong way and stops"},
             "The features move on straight lines through the image centre, which a pure backward translation produces: the camera runs away (Chaumette 1998)."),
    "06.1": ("A grasp has a large minimum singular value of its grasp map. Is it in force closure?",
             {"a": "yes, always", "b": "not necessarily: the grasp map ignores that contacts can only push and friction is bounded",
              "c": "never"},
             "sigma_min measures how well contact forces map to wrenches if any force were allowed; closure needs the cones."),
    "06.2": ("Why can Ferrari-Canny epsilon change when the object is described in millimetres instead of metres?",
             {"a": "it cannot", "b": "torques scale with length, so without a torque scale the force-torque balance changes",
              "c": "qhull is not scale invariant"},
             "Forces and torques have different units; dividing torques by a length (torque_scale) makes epsilon unit-consistent."),
    "07.1": ("Why flip mesh normals before computing closure or metrics?",
             {"a": "meshes store inward normals", "b": "mesh normals point outward; the course's contact normals point into the object",
              "c": "it does not matter"},
             "Forces act on the object along the inward normal; a mesh's face normals point out of the solid."),
    "07.2": ("The lab report: successful grasps \"tend to occur on large faces, where the tolerance in positioning is harder\". "
             "What does a positioning error of a few millimetres do to a squeeze across two large parallel faces, compared with small ones?",
             {"a": "it breaks closure more often: there is more room to miss the face's centre",
              "b": "it breaks closure less often: the contacts stay on the same faces, with the same normals",
              "c": "the face size makes no difference to closure"},
             "Follow one displaced contact: where does it land, and with which normal, on a large face and on a small one? Closure of a "
             "squeeze depends on the normals and the line between the contacts, not on the distance from the face's centre "
             "(lesson 07, section 4 computes it against the closed form of unbounded faces)."),
    "08.1": ("PCA gives a point cloud's normals up to sign. How does this lesson fix the sign?",
             {"a": "it doesn't need to", "b": "it flips each normal to point away from an interior point (the centroid)",
              "c": "it takes the sign from the friction coefficient"},
             "An eigenvector has no preferred sign; orienting away from an interior point (or toward the sensor) makes normals outward."),
    "11.1": ("Each grasp was tried several times. Why does the AUC's bootstrap resample grasps, not trials?",
             {"a": "it is faster", "b": "a grasp's repeats share its metric value and much of its outcome, so they are not independent samples",
              "c": "resampling trials would bias the AUC itself"},
             "Treating correlated repeats as independent shrinks the interval: the honest unit of evidence is the grasp."),
    "11.2": ("A top-down grasp on a cylinder fails the two-contact force-closure test at the sampled points, yet lifts with flat pads. Why?",
             {"a": "the simulator ignores friction", "b": "a flat pad touches where the surface is parallel to the pad, and on a cylinder those tangent points are antipodal",
              "c": "pads add suction"},
             "The metric scores the sampled points; a pad makes its own contacts, wherever the sampled points were."),
    "11.3": ("Added alone to MuJoCo's default settings, which tuned setting stops the held bar creeping in the grip at every "
             "friction that lifts it (lesson 11, section 3)?",
             {"a": "the elliptic friction cone", "b": "impratio 10", "c": "the noslip pass", "d": "none of the three alone"},
             "Read each row of the one-setting table at every friction that lifts, not only at mu 0.5: its slip at mu 0.5, at mu 1 "
             "and its worst lifted slip, against the tuned settings' 0.1 mm."),
    "11.4": ("Pooled over the five objects, an oracle that knows only each object's success rate scores a ROC AUC above 0.7. "
             "What does that say about pooled AUCs?",
             {"a": "the oracle ranks the grasps on each object well",
              "b": "a pooled AUC also compares a success on one object with a failure on another, so ranking the objects earns credit",
              "c": "the bootstrap over grasps inflates pooled AUCs"},
             "Ask which pairs of trials a pooled AUC compares, and what the oracle can say about two grasps on the same object "
             "(the within-object AUC, roc_auc(..., strata=object), compares only pairs on one object)."),
    "12.1": ("Why does Thompson sampling keep sampling a grasp whose posterior mean is below the leader's?",
             {"a": "it adds an exploration bonus proportional to the posterior's standard deviation",
              "b": "it pulls each grasp with the posterior probability that it is the best, and an uncertain posterior still reaches above the leader's",
              "c": "it pulls a random grasp a fixed fraction of the time"},
             "Probability matching: theta_k ~ Beta(alpha_k, beta_k) and the largest draw is pulled, so a grasp is pulled as often as "
             "the posterior thinks it might be the best. A wide posterior wins some draws; a grasp surely worse almost never does."),
    "12.2": ("From a uniform prior, a grasp closed in 3 of 4 perturbed force-closure tests. Its posterior mean robust probability?",
             {"a": "3/4", "b": "4/6, about 0.67", "c": "3/5"},
             "Beta(1, 1) updated by 3 successes and 1 failure is Beta(4, 2), mean 4 / (4 + 2): the prior acts as one success and one failure."),
    "12.3": ("Why can iterative pruning miss the best grasp however many samples it is given after a pruning round, "
             "while Thompson sampling cannot?",
             {"a": "pruning uses a smaller budget", "b": "a grasp pruned on a few noisy samples is never sampled again, so losing the best one early is final",
              "c": "pruning uses the wrong prior"},
             "Pruning decides on posterior means after a few samples per grasp; Thompson sampling never rules a grasp out, it only samples it less."),
    "12.4": ("The correlated variant counts an outcome on grasp j as k_ij of a success or failure of grasp i. What goes wrong with a kernel far "
             "wider than the distances over which robust probability changes?",
             {"a": "nothing: more shared evidence is always better", "b": "it becomes independent Thompson sampling",
              "c": "each grasp's posterior is dominated by its neighbours', so a good grasp among poor neighbours is underrated"},
             "Shared evidence is a bias toward the neighbours' probability: it pays while neighbours are alike (a few millimetres, the "
             "position noise) and misleads beyond."),
}
"""Knowledge checks: question, options and explanation (the answers are stored hashed below)."""


def _quiz_hash(qid: str, answer: str) -> str:
    return hashlib.sha256(f"gradelib|quiz|{qid}|{answer}".encode()).hexdigest()[:24]


def quiz(qid: str, answer_fn) -> CheckResult:
    """Knowledge check ``qid``: ``answer_fn()`` returns an option letter; prints the explanation.

    Examples
    --------
    >>> quiz("01.1", lambda: "b").score
    1
    """
    question, options, explanation = QUIZZES[qid]
    result = CheckResult(f"quiz {qid}: {question}")
    try:
        answer = str(answer_fn()).strip().lower()
    except NotImplementedError:
        result.rows.append(("answer", NOT_ATTEMPTED, "options: " + "; ".join(f"{k}) {v}" for k, v in options.items())))
        return result
    if answer not in options:
        result.rows.append(("answer", "FAILED", f"answer with one of {sorted(options)}"))
    elif _quiz_hash(qid, answer) == QUIZ_ANSWERS[qid]:
        result.rows.append(("answer", "passed", f"right: {explanation}"))
    else:
        result.rows.append(("answer", "FAILED", f"not quite ({answer}) {options[answer]}. {explanation}"))
    return result


QUIZ_ANSWERS = {
    '01.1': '6c2672d7d4f01beca7da8357',
    '01.2': '4913b3bd482c1c11d88f8731',
    '02.1': 'df63a7843574bc5bd25b0906',
    '02.2': '6c080e43cfbf9bb893b7bcf8',
    '02.3': 'b27bd5b317f0b77370d24604',
    '03.1': '588a477f2fd7deb1c854ee78',
    '03.2': '959ab073b1009c10d2538464',
    '03.3': 'b20134de8ef6ca67b12363a8',
    '04.1': '6615a6005a60fb0b752552da',
    '04.2': '659e45a6c59045fdf2a46aeb',
    '05.1': '777b6cc2c2f4a5f483aa7db4',
    '05.2': 'ced99794658ee3f212b7a483',
    '05.3': '874a5a0936148918a0085a04',
    '09.1': '59ce601fcbe778b8fafbb777',
    '09.2': '935f84b9e3848ef297f4151a',
    '10.1': '0053bb3b9aae0fc8a5345314',
    '10.2': '2987c49b0cac6912d23fb0af',
    '06.1': '16179b129aeaa244953c62fe',
    '06.2': '98d39850d4edce5cd324daba',
    '07.1': '89c2345c5f26c3490be3056a',
    '07.2': 'a9b15bc500fcbd810493fd7e',
    '08.1': '7b747521d2ebfe232c8b8d8b',
    '11.1': '64f867ef1e04a0a8a093fa7f',
    '11.2': '6b1c643e3812c5ab0c7263e3',
    '11.3': '0b1038d70d87bcc58892eb4a',
    '11.4': '3e87d6eb2a47b482f72fdbd5',
    '12.1': '8ca44e1ce2c0b735714fb036',
    '12.2': 'fab81f10d6b64638f0340a0c',
    '12.3': '3d644b5f098f8e0111b8fdec',
    '12.4': 'aefae549e224847d8637ed5c',
}
"""Salted hashes of the right option of each quiz (tests check that exactly one option matches)."""
