"""The J̇v term of ``connect`` equality constraints, which MuJoCo C has and MJX (4.1, 4.2) lacks.

Since MuJoCo 4 the C engine subtracts the velocity-product acceleration J̇v of each
``connect`` (and ``weld``) equality from that constraint's reference acceleration
(``mj_referenceConstraint`` → ``mj_Jdotv``; MuJoCo's changelog, "the centripetal/Coriolis
acceleration term J̇v … for connect and weld equality constraints").  MJX's
``make_constraint`` computes ``aref = −B·Jv − K·I·r`` without it, and MJX's own tests scale
the velocities down by 100 to hide the difference.  For a connect joining anchor points
p₁ on body 1 and p₂ on body 2,

    J̇v = a₁ − a₂ at q̈ = 0,

the velocity-product accelerations of the two body-fixed points, which
``mujoco.mjx._src.support.jac_dot`` gives (the same formula as C's ``mj_jacDot``: ``cdof_dot``,
with the current body rate for a free joint's rotation).  :class:`ConnectBias` subtracts it
from MJX's connect rows after the velocity stage, so that the unmanned bicycle's loop closure
(its one connect) has the reference acceleration of MuJoCo C.
"""

from __future__ import annotations

import jax
import mujoco
import numpy as np
from mujoco import mjx
from mujoco.mjx._src import support as mjx_support  # jac_dot: C's mj_jacDot


class ConnectBias:
    """Subtracts J̇v from the reference accelerations of a compiled model's connect rows.

    MJX builds the connect rows first, three per connect equality in id order
    (``constraint.make_constraint``), so they are rows 0 … 3·n − 1.  Welds would need their
    rotational J̇v as well: the bicycles have none, and a model with one is refused.
    """

    def __init__(self, mj: mujoco.MjModel) -> None:
        types = np.asarray(mj.eq_type)
        if np.any(types == mujoco.mjtEq.mjEQ_WELD):
            raise ValueError("equality: a weld needs the rotational J̇v term, which bikesim.mjx lacks")
        self.ids = np.nonzero(types == mujoco.mjtEq.mjEQ_CONNECT)[0]
        self.enabled = self.ids.size > 0 and not mj.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_EQUALITY
        site = np.asarray(mj.eq_objtype)[self.ids] == mujoco.mjtObj.mjOBJ_SITE
        obj1, obj2 = np.asarray(mj.eq_obj1id)[self.ids], np.asarray(mj.eq_obj2id)[self.ids]
        self.site, self.obj = site, (obj1, obj2)
        self.body = tuple(
            np.where(site, np.asarray(mj.site_bodyid)[o] if mj.nsite else o, o) for o in (obj1, obj2)
        )

    def _anchors(self, m: mjx.Model, d: mjx.Data, k: int) -> tuple[jax.Array, jax.Array]:
        """World anchor points of connect ``k`` (as MJX's and C's connect rows)."""
        eq = int(self.ids[k])
        points = []
        for side, anchor in ((0, slice(0, 3)), (1, slice(3, 6))):
            obj, body = int(self.obj[side][k]), int(self.body[side][k])
            if self.site[k]:
                points.append(d.site_xpos[obj])
            else:
                points.append(d.xmat[body] @ m.eq_data[eq, anchor] + d.xpos[body])
        return points[0], points[1]

    def apply(self, m: mjx.Model, d: mjx.Data) -> mjx.Data:
        """``d`` (its velocity stage computed) with J̇v subtracted from its connect rows' aref."""
        if not self.enabled:
            return d
        aref = d._impl.efc_aref
        for k, eq in enumerate(self.ids):
            p1, p2 = self._anchors(m, d, k)
            jd1 = mjx_support.jac_dot(m, d, p1, int(self.body[0][k]))[0]
            jd2 = mjx_support.jac_dot(m, d, p2, int(self.body[1][k]))[0]
            bias = (jd1 - jd2).T @ d.qvel
            aref = aref.at[3 * k : 3 * k + 3].add(-bias * d.eq_active[eq])
        return d.tree_replace({"_impl.efc_aref": aref})
