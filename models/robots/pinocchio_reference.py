"""Reference values of Pinocchio for the URDF robots of this folder.

For each robot: 25 random states (seeded), the joint-space mass matrix M(q)
(`crba`, upper triangle mirrored into the lower) and the bias forces
b(q, v) = C(q, v) v + g(q) (`nonLinearEffects`), Pinocchio's convention
being M v̇ + b = τ; gravity 9.81 m/s² along −z (Pinocchio's default).
The Panda's finger joints are locked at zero (`buildReducedModel`), leaving
the 7 arm joints; `ur5_floating` is the UR5 on a free base (a composite root
joint of three slides and Z-Y-X rotations, 12 coordinates); `solo12` the
quadruped with its base fixed (a tree of four legs, 12 joints). Joint damping is not in Pinocchio's b; the tests add it.

    pip install pin example-robot-data    # Pinocchio 4.1.0 made the committed files
    python3 models/robots/pinocchio_reference.py

writes tests/data/<robot>_pinocchio.txt: one line per state,
`q… | v… | M row-major… | b…`, numbers printed with 17 significant digits.
"""

import os

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "..", "tests", "data")


def panda():
    model = pin.buildModelFromUrdf(os.path.join(HERE, "panda.urdf"))
    locked = [model.getJointId(n) for n in ("panda_finger_joint1", "panda_finger_joint2")]
    return pin.buildReducedModel(model, locked, np.zeros(model.nq))


def ur5():
    return pin.buildModelFromUrdf(os.path.join(HERE, "ur5_robot.urdf"))


def solo12():
    return pin.buildModelFromUrdf(os.path.join(HERE, "solo12.urdf"))


def ur5_floating():
    # The macro's `floating_base`: slides along world x, y, z, then Z-Y-X
    # rotations, as one composite root joint (q and v are then the six
    # coordinates and their rates, as in the generated code).
    root = pin.JointModelComposite()
    for joint in (pin.JointModelPX(), pin.JointModelPY(), pin.JointModelPZ(),
                  pin.JointModelRZ(), pin.JointModelRY(), pin.JointModelRX()):
        root.addJoint(joint)
    return pin.buildModelFromUrdf(os.path.join(HERE, "ur5_robot.urdf"), root)


def main():
    rng = np.random.default_rng(20261216)
    os.makedirs(OUT, exist_ok=True)
    for name, build in (("ur5", ur5), ("panda", panda), ("ur5_floating", ur5_floating),
                        ("solo12", solo12)):
        model = build()
        data = model.createData()
        lines = [
            f"# Pinocchio {pin.__version__}, {name}: {model.nq} joints "
            f"{[model.names[i] for i in range(1, model.njoints)]}; q | v | M | b"
        ]
        for _ in range(25):
            q = rng.uniform(-np.pi, np.pi, model.nq)
            v = rng.uniform(-2.0, 2.0, model.nv)
            m = pin.crba(model, data, q)
            m = np.triu(m) + np.triu(m, 1).T
            b = pin.nonLinearEffects(model, data, q, v)
            fields = [q, v, m.reshape(-1), b]
            lines.append(" | ".join(" ".join(f"{x:.17g}" for x in f) for f in fields))
        path = os.path.join(OUT, f"{name}_pinocchio.txt")
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
