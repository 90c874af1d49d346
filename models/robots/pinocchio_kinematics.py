"""Pinocchio's kinematics of the URDF robots of this folder, for the
generated outputs (`tests/urdf_outputs.rs`).

For each robot (the UR5, the Panda arm with its fingers locked, the Solo12
with its base fixed, built as in `pinocchio_reference.py`) and a tool frame
fixed to one link (the same `frame(tool, link, xyz, rpy)` the Rust
declarations of `models/src/robots.rs` give), at 25 random states (seeded):

- the pose of every link (Pinocchio's BODY frames, which are the URDF's
  links) after `forwardKinematics` + `updateFramePlacements`: the rotation
  column by column, then the translation;
- the tool frame's 6 × N Jacobian (`computeFrameJacobian`) in WORLD, LOCAL
  and LOCAL_WORLD_ALIGNED, column by column;
- its classical acceleration (`getFrameClassicalAcceleration` after
  `forwardKinematics(q, v, 0)`) in the same three conventions;
- the centre of mass (`centerOfMass`) and its 3 × N Jacobian
  (`jacobianCenterOfMass`), column by column.

    pip install pin example-robot-data    # Pinocchio 4.1.0 made the committed files
    python3 models/robots/pinocchio_kinematics.py

writes tests/data/<robot>_kinematics.txt: a header naming the links in
order, then one line per state, `q | v | poses | J_world | J_local | J_lwa |
a_world | a_local | a_lwa | com | J_com`, numbers with 17 significant
digits.
"""

import os

import numpy as np
import pinocchio as pin

from pinocchio_reference import HERE, OUT, panda, solo12, ur5

# (robot, build, tool link, xyz, rpy): as in models/src/robots.rs.
ROBOTS = (
    ("ur5", ur5, "wrist_3_link", [0.01, -0.02, 0.15], [0.1, -0.2, 0.3]),
    ("panda", panda, "panda_hand", [0.0, 0.0, 0.1034], [0.0, 0.0, -0.785398163397448]),
    ("solo12", solo12, "FL_FOOT", [0.0, 0.0, -0.016], [0.0, 0.0, 0.0]),
)

REFERENCES = (pin.ReferenceFrame.WORLD, pin.ReferenceFrame.LOCAL,
              pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)


def rpy(r):
    return pin.rpy.rpyToMatrix(r[0], r[1], r[2])


def flat(m):
    """Column by column (the Rust side's order)."""
    return np.asarray(m).reshape(-1, order="F")


def main():
    rng = np.random.default_rng(20261225)
    os.makedirs(OUT, exist_ok=True)
    for name, build, link, xyz, angles in ROBOTS:
        model = build()
        parent = model.frames[model.getFrameId(link)]
        placement = parent.placement * pin.SE3(rpy(angles), np.array(xyz))
        tool = model.addFrame(pin.Frame("tool", parent.parentJoint, model.getFrameId(link),
                                        placement, pin.FrameType.OP_FRAME))
        data = model.createData()
        links = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
        lines = [
            f"# Pinocchio {pin.__version__}, {name}: nq {model.nq}, tool on {link} at xyz "
            f"{xyz} rpy {angles}; links: {' '.join(links)}"
        ]
        for _ in range(25):
            q = rng.uniform(-np.pi, np.pi, model.nq)
            v = rng.uniform(-2.0, 2.0, model.nv)
            pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
            pin.updateFramePlacements(model, data)
            poses = []
            for l in links:
                m = data.oMf[model.getFrameId(l)]
                poses.extend(flat(m.rotation))
                poses.extend(m.translation)
            pin.computeJointJacobians(model, data, q)
            jac = [flat(pin.computeFrameJacobian(model, data, q, tool, r)) for r in REFERENCES]
            acc = [pin.getFrameClassicalAcceleration(model, data, tool, r).vector
                   for r in REFERENCES]
            com = pin.centerOfMass(model, data, q)
            jcom = flat(pin.jacobianCenterOfMass(model, data, q))
            fields = [q, v, np.array(poses)] + jac + acc + [com, jcom]
            lines.append(" | ".join(" ".join(f"{x:.17g}" for x in f) for f in fields))
        path = os.path.join(OUT, f"{name}_kinematics.txt")
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
