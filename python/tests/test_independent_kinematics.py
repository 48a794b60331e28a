"""The engine's robot-hand kinematics against an independent implementation: MuJoCo.

`syngrasp analyze` reports the world position of every contact and the hand Jacobian J
(millimetres, radians). MuJoCo computes the same from the same file (MJCF directly, URDF
through its own importer) with `mj_kinematics` and `mj_jac`, in metres; both are compared
in the engine's units:

- the four bundled hands at seeded random postures inside and outside their limits, with
  and without a `pose`, hard-finger contacts on the fingertips (`{"finger", "tip"}`), the
  palm and intermediate links (`{"link", "point"}`);
- seeded random synthetic MJCF hands: every orientation attribute (`quat`, `axisangle`,
  `euler` under several `eulerseq`, `xyaxes`, `zaxis` including -z, axes within 1e-9 of it
  and 2e-4 off it), `<compiler angle>` degree and radian, hinge and slide joints with `pos`, `axis`, `ref`
  and `range`, `<default>` classes with `childclass`, `<frame>`s (the root body inside
  frames under `<worldbody>` too), joints of the root body (dropped by the engine);
- seeded random synthetic URDF hands: origins with large `rpy`, non-unit axes, revolute,
  continuous, prismatic and fixed joints, same-kind `<mimic>`s, elements in shuffled order;
- couplings across units (URDF `<mimic>`, MJCF `<equality><joint>`) of a prismatic joint to
  a revolute one and back: J S along the coupling equals MuJoCo's central difference with
  the coupling applied by hand (0.01 m/rad is 10 mm/rad in S).

Positions and J entries agree to 1e-9 (mm, and mm/rad or mm/mm), absolute: the two
implementations differ by round-off only, below 1e-12 here (positions of up to a few hundred
millimetres and lever arms as long; the same in runs of ten times as many synthetic hands).
The bound leaves a wide margin, and a mistake of convention, unit or threshold is far above
it (a rotation off by 1e-7 rad moves a point 50 mm away by 5e-6 mm).

MuJoCo is a requirement of this module (scripts/python.sh installs it). When `import mujoco`
fails, every test here fails if the environment variable CI is set (non-empty), so that a CI
run cannot pass without this check, and is skipped otherwise.
"""

import json
import os
import re
import subprocess

import numpy as np
import pytest

from conftest import ROOT, SYNGRASP_CLI

try:
    import mujoco
except ImportError as missing:
    mujoco = None
    MUJOCO_IMPORT_ERROR = str(missing)

TOLERANCE = 1e-9  # mm for positions; mm/rad (hinge columns) or mm/mm (slide columns) for J
COUPLING_TOLERANCE = 1e-6  # mm/rad: J S against a central difference of step 1e-5
HANDS = os.path.join(ROOT, "models", "hands")
BUNDLED_HANDS = {
    "allegro_urdf": {"urdf": os.path.join(HANDS, "allegro_hand_urdf", "allegro_hand_right.urdf")},
    "barrett_urdf": {"urdf": os.path.join(HANDS, "barrett_hand_urdf", "bhand_model.urdf")},
    "leap_urdf": {"urdf": os.path.join(HANDS, "leap_hand_urdf", "leap_hand_right.urdf")},
    "leap_mjcf": {"mjcf": os.path.join(HANDS, "leap_hand_mjcf", "right_hand.xml")},
}
ROOT_BODY = 1  # MuJoCo's first body under the world: the hand's root (palm), placed by `pose`
# MuJoCo refuses moving bodies without mass; the value does not matter to kinematics.
URDF_INERTIAL = (
    '<inertial><origin xyz="0 0 0"/><mass value="0.1"/>'
    '<inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>'
)
MJCF_INERTIAL = '<inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>'


def require_mujoco():
    if mujoco is None:
        message = f"MuJoCo is needed as the independent reference: import mujoco failed ({MUJOCO_IMPORT_ERROR})"
        if os.environ.get("CI"):
            pytest.fail(message + "; CI is set, so this is a failure (scripts/python.sh installs mujoco)")
        pytest.skip(message)


@pytest.fixture(autouse=True)
def in_tmp_path(tmp_path, monkeypatch):
    # MuJoCo appends its warnings to MUJOCO_LOG.TXT in the working directory.
    monkeypatch.chdir(tmp_path)


# ----------------------------------------------------------------------------- the engine
def analyze(tmp_path, name, scene):
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(scene))
    done = subprocess.run([SYNGRASP_CLI, "analyze", str(path)], capture_output=True, text=True)
    assert done.returncode == 0, f"{name}: syngrasp analyze {path} failed: {done.stderr.strip()}"
    return json.loads(done.stdout), path


def hand_report(tmp_path, name, hand):
    """The engine's report of a hand at q = 0 without contacts: `hand` (joints in q order,
    limits, links, fingers) and the default synergy matrix `S`."""
    report, _ = analyze(tmp_path, name + "-hand", {"version": 1, "hand": hand, "contacts": []})
    return report


# ----------------------------------------------------------------------------- MuJoCo
class MujocoReference:
    """World points and their Jacobians from MuJoCo, converted to the engine's units."""

    def __init__(self, model):
        self.model = model
        self.data = mujoco.MjData(model)
        self.root_pos = model.body_pos[ROOT_BODY].copy()
        self.root_quat = model.body_quat[ROOT_BODY].copy()

    def joint(self, name):
        j = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, name)
        assert j >= 0, f"MuJoCo has no joint {name!r}"
        return j

    def is_slide(self, name):
        return self.model.jnt_type[self.joint(name)] == mujoco.mjtJoint.mjJNT_SLIDE

    def body(self, name):
        b = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
        assert b >= 0, f"MuJoCo has no body {name!r}"
        return b

    def is_leaf(self, name):
        return not np.any(self.model.body_parentid[1:] == self.body(name))

    def set_posture(self, joint_names, q, pose=None):
        """q in the engine's units (rad, mm) by joint name; joints not named (the root's) at qpos0."""
        m, d = self.model, self.data
        d.qpos[:] = m.qpos0
        self.columns = []  # (MuJoCo dof, metres per unit of q) in q order
        for name, value in zip(joint_names, q):
            j = self.joint(name)
            metres_per_unit = 1e-3 if self.is_slide(name) else 1.0
            d.qpos[m.jnt_qposadr[j]] = value * metres_per_unit
            self.columns.append((m.jnt_dofadr[j], metres_per_unit))
        m.body_pos[ROOT_BODY] = self.root_pos
        m.body_quat[ROOT_BODY] = self.root_quat
        if pose is not None:
            # The engine's pose replaces the root's placement (frames around it included),
            # as MuJoCo's compiled body_pos/body_quat of the root do.
            pose = np.asarray(pose, float)
            m.body_pos[ROOT_BODY] = pose[:3, 3] / 1000.0
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, pose[:3, :3].reshape(9))
            m.body_quat[ROOT_BODY] = quat
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)  # the dof axes mj_jac uses

    def position(self, body_name, point_mm):
        b = self.body(body_name)
        return 1000.0 * (self.data.xpos[b] + self.data.xmat[b].reshape(3, 3) @ (np.asarray(point_mm) / 1000.0))

    def point(self, body_name, point_mm):
        """World position (mm) and 3 x nq translational Jacobian (mm/rad, mm/mm) of a body's point."""
        world_m = self.position(body_name, point_mm) / 1000.0
        jacp = np.zeros((3, self.model.nv))
        mujoco.mj_jac(self.model, self.data, jacp, None, world_m, self.body(body_name))
        jacobian = np.stack([jacp[:, dof] * 1000.0 * metres_per_unit for dof, metres_per_unit in self.columns], 1)
        return world_m * 1000.0, jacobian


def urdf_for_mujoco(text):
    """A URDF as MuJoCo's importer should read it here: no geometry (no mesh files to find),
    the same small inertial on every link (MuJoCo refuses moving bodies without mass), and
    static bodies kept (fusestatic off), so that every link keeps its own body and name."""
    text = re.sub(r"<(visual|collision|inertial)[\s>].*?</\1>", "", text, flags=re.S)
    text = re.sub(r"(<link\b[^>]*?)/>", r"\1></link>", text)
    text = re.sub(r"(<link\b[^>]*>)", r"\1" + URDF_INERTIAL, text)
    return re.sub(
        r"(<robot\b[^>]*>)", r'\1<mujoco><compiler fusestatic="false" discardvisual="false"/></mujoco>', text, count=1
    )


def mujoco_reference(tmp_path, name, hand):
    if "mjcf" in hand:
        return MujocoReference(mujoco.MjModel.from_xml_path(hand["mjcf"]))
    with open(hand["urdf"]) as f:
        text = urdf_for_mujoco(f.read())
    path = tmp_path / f"{name}.mujoco.urdf"
    path.write_text(text)
    return MujocoReference(mujoco.MjModel.from_xml_path(str(path)))


# ----------------------------------------------------------------------------- comparison
def random_rotation(rng):
    quat = rng.normal(size=4)
    w, x, y, z = quat / np.linalg.norm(quat)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def random_pose(rng):
    pose = np.eye(4)
    pose[:3, :3] = random_rotation(rng)
    pose[:3, 3] = rng.uniform(-200, 200, 3)
    return pose


def random_point(rng):
    return [float(x) for x in rng.uniform(-30, 30, 3)]


def describe(contact, link):
    if contact.get("tip"):
        return f"tip of finger {contact['finger']} (link {link!r})"
    return f"link {link!r} point {contact['point']}"


def check_against_mujoco(tmp_path, scene_name, hand, reference, joint_names, q, contacts, contact_links, pose=None):
    """Runs the engine on one posture and asserts every contact's position and rows of J
    equal MuJoCo's."""
    scene = {"version": 1, "hand": hand, "q": [float(v) for v in q], "contacts": contacts}
    if pose is not None:
        scene["pose"] = np.asarray(pose).tolist()
    report, scene_path = analyze(tmp_path, scene_name, scene)
    reference.set_posture(joint_names, q, pose)
    engine_jacobian = np.array(report["J"], float).reshape(3 * len(contacts), len(joint_names))
    problems = []
    for i, (contact, link) in enumerate(zip(contacts, contact_links)):
        position, jacobian = reference.point(link, [0, 0, 0] if contact.get("tip") else contact["point"])
        engine_position = np.array(report["contacts"][i]["point"], float)
        position_error = np.abs(engine_position - position).max()
        jacobian_error = np.abs(engine_jacobian[3 * i : 3 * i + 3] - jacobian).max()
        if not (position_error <= TOLERANCE and jacobian_error <= TOLERANCE):
            problems.append(
                f"contact {i}, {describe(contact, link)}: position engine {engine_position.tolist()} "
                f"MuJoCo {position.tolist()} (off by {position_error:.3g} mm), J rows off by {jacobian_error:.3g}"
            )
    q_text = "[" + ", ".join(f"{v:.6g}" for v in q) + "]"
    assert not problems, (
        f"{scene_name}: q = {q_text}{' with a pose' if pose is not None else ''} (scene {scene_path}):\n  "
        + "\n  ".join(problems[:6])
    )


def fingertip_links(label, description, reference):
    """The leaf link of each finger (a finger is named after it), which MuJoCo must see as a
    leaf body too: `{"finger", "tip"}` is its origin."""
    tips = [finger["name"] for finger in description["fingers"]]
    for tip in tips:
        assert reference.is_leaf(tip), f"{label}: the tip link {tip!r} of a finger has child bodies in MuJoCo"
    return tips


def random_q(rng, reference, joint_names, limits, outside):
    """Inside the limits, or (outside) up to 30% of the range beyond them; unlimited slides
    (the engine's +-1000 mm) within +-100 mm."""
    q = []
    for name, (low, high) in zip(joint_names, limits):
        j = reference.joint(name)
        if reference.is_slide(name) and not reference.model.jnt_limited[j]:
            low, high = -100.0, 100.0
        margin = 0.3 * (high - low) if outside else 0.0
        q.append(rng.uniform(low - margin, high + margin))
    return q


# ----------------------------------------------------------------------------- (a) bundled hands
@pytest.mark.parametrize("hand_name", sorted(BUNDLED_HANDS))
def test_bundled_hands_agree_with_mujoco(tmp_path, hand_name):
    require_mujoco()
    hand = BUNDLED_HANDS[hand_name]
    rng = np.random.default_rng([1, sorted(BUNDLED_HANDS).index(hand_name)])
    description = hand_report(tmp_path, hand_name, hand)["hand"]
    reference = mujoco_reference(tmp_path, hand_name, hand)
    joints, links = description["joints"], description["links"]
    limits = np.array(description["limits"], float)
    tips = fingertip_links(hand_name, description, reference)
    palm = links[0]
    intermediate = [link for link in links if link != palm and link not in tips]
    for sample in range(6):
        outside = sample >= 4
        if outside:
            # Every joint beyond one of its limits: the engine does not clamp q.
            beyond = rng.uniform(0.1, 1.0, len(joints))
            q = np.where(rng.random(len(joints)) < 0.5, limits[:, 0] - beyond, limits[:, 1] + beyond)
        else:
            q = rng.uniform(limits[:, 0], limits[:, 1])
        contacts = [{"finger": i, "tip": True, "type": "hard_finger"} for i in range(len(tips))]
        contact_links = list(tips)
        for link in [palm] + list(rng.choice(intermediate, 5, replace=False)):
            contacts.append({"link": str(link), "point": random_point(rng), "type": "hard_finger"})
            contact_links.append(str(link))
        pose = random_pose(rng) if sample % 2 else None
        scene_name = f"{hand_name}-q{sample}"
        check_against_mujoco(tmp_path, scene_name, hand, reference, joints, q, contacts, contact_links, pose)


# ----------------------------------------------------------------------------- (b) synthetic MJCF
EULER_SEQUENCES = ["xyz", "XYZ", "zyx", "ZYX", "xzx", "XZX", "zxz", "xYz", "ZyX", "yxz", "YXZ", "zYx", "xYx", "yzy"]
# z axes at and near MuJoCo's special cases: +-z, and axes within a sine of 1e-7 of them, are
# the identity or a half turn about x; the others (2e-4 off -z too) the minimal rotation from z.
SPECIAL_Z_AXES = ["0 0 1", "0 0 -1", "0 0 -2.5", "1e-9 0 -1", "0 -3e-12 -1", "2e-4 -1e-4 -1", "0 1 0", "1 0 0"]
NUMBER = "{:.6g}".format


def numbers(*values):
    return " ".join(NUMBER(v) for v in values)


class SyntheticMjcf:
    """A random MJCF hand: a palm (the root body, maybe with a joint of its own and inside
    frames) and 1-3 fingers of 2-4 bodies with 0-3 joints each, side bodies without joints."""

    CLASSES = ["A", "B", "C", "D"]

    def __init__(self, rng):
        self.rng = rng
        self.angle = rng.choice(["", "degree", "radian"])  # '' is MuJoCo's default, degrees
        self.degrees = self.angle != "radian"
        self.eulerseq = EULER_SEQUENCES[rng.integers(len(EULER_SEQUENCES))]
        self.bodies = []
        self.joint_count = 0  # of the fingers (the root body's is not the hand's)

    def angle_text(self, radians):
        return np.degrees(radians) if self.degrees else radians

    def orientation(self):
        r = self.rng
        kind = r.integers(7)
        if kind == 1:
            return f' quat="{numbers(*(r.normal(size=4) * r.uniform(0.3, 3)))}"'  # not normalised
        if kind == 2:
            return f' axisangle="{numbers(*(r.normal(size=3) * r.uniform(0.3, 3)), self.angle_text(r.uniform(-4, 4)))}"'
        if kind == 3:
            return f' euler="{numbers(*(self.angle_text(a) for a in r.uniform(-3.5, 3.5, 3)))}"'
        if kind == 4:
            return f' xyaxes="{numbers(*r.normal(size=6))}"'
        if kind == 5:
            return f' zaxis="{numbers(*(r.normal(size=3) * r.uniform(0.3, 3)))}"'
        if kind == 6:
            return f' zaxis="{SPECIAL_Z_AXES[r.integers(len(SPECIAL_Z_AXES))]}"'
        return ""

    def childclass(self, probability):
        return f' childclass="{self.CLASSES[self.rng.integers(4)]}"' if self.rng.random() < probability else ""

    def default_joint_attributes(self, allow_type=True):
        r = self.rng
        text = ""
        if allow_type and r.random() < 0.4:
            text += ' type="slide"' if r.random() < 0.4 else ' type="hinge"'
        if r.random() < 0.6:
            text += f' axis="{numbers(*r.normal(size=3))}"'
        if r.random() < 0.5:
            text += f' pos="{numbers(*r.uniform(-0.02, 0.02, 3))}"'
        if r.random() < 0.4:
            text += f' ref="{NUMBER(r.uniform(-0.02, 0.02))}"'  # small as an angle or as metres
        return text

    def defaults(self):
        joint = self.default_joint_attributes
        main = f"<joint{joint(allow_type=False)}/>" if self.rng.random() < 0.5 else ""
        return (
            f"<default>{main}\n"
            f'  <default class="A"><joint{joint()}/>\n'
            f'    <default class="B"><joint{joint()}/></default>\n'
            f'    <default class="C"><joint{joint()}/>\n'
            f'      <default class="D"><joint{joint()}/></default></default>\n'
            "  </default>\n</default>\n"
        )

    def joint(self, name):
        """A joint; its range and ref in its own type's unit when it names the type (a type
        from a class leaves the joint without range)."""
        r = self.rng
        text = f'<joint name="{name}"'
        if r.random() < 0.35:
            text += f' class="{self.CLASSES[r.integers(4)]}"'
        kind = None
        if r.random() < 0.5:
            kind = "slide" if r.random() < 0.3 else "hinge"
            text += f' type="{kind}"'
        if r.random() < 0.6:
            text += f' axis="{numbers(*(r.normal(size=3) * r.uniform(0.2, 3)))}"'
        if r.random() < 0.6:
            text += f' pos="{numbers(*r.uniform(-0.03, 0.03, 3))}"'
        if kind is not None:
            # (radians, written in the compiler's angle unit) or metres; ref span, range start, width
            unit, ref, start, width = {
                "hinge": (self.angle_text, 1.0, (-1.5, 0.5), (0.1, 2.0)),
                "slide": (lambda x: x, 0.02, (-0.05, 0.02), (0.005, 0.05)),
            }[kind]
            if r.random() < 0.4:
                text += f' ref="{NUMBER(unit(r.uniform(-ref, ref)))}"'
            if r.random() < 0.5:
                low = r.uniform(*start)
                text += f' range="{numbers(unit(low), unit(low + r.uniform(*width)))}"'
        elif r.random() < 0.3:
            text += f' ref="{NUMBER(r.uniform(-0.02, 0.02))}"'
        return text + "/>"

    def new_body(self):
        name = f"b{len(self.bodies)}"
        self.bodies.append(name)
        return name

    def body(self, depth):
        r = self.rng
        name = self.new_body()
        position = numbers(*r.uniform(-0.05, 0.05, 3))
        text = f'<body name="{name}" pos="{position}"{self.orientation()}{self.childclass(0.3)}>{MJCF_INERTIAL}'
        for _ in range(r.choice([0, 1, 1, 1, 2, 2, 3])):
            text += self.joint(f"j{self.joint_count}")
            self.joint_count += 1
        if depth < 4 and (depth == 1 or r.random() < 0.75):
            if r.random() < 0.2:  # a side body without a joint (a sensor)
                position = numbers(*r.uniform(-0.02, 0.02, 3))
                text += f'<body name="{self.new_body()}" pos="{position}"{self.orientation()}/>'
            text += self.in_frame(self.body(depth + 1), 0.3, with_childclass=True)
        return text + "</body>\n"

    def in_frame(self, text, probability, with_childclass=False):
        if self.rng.random() >= probability:
            return text
        attributes = f'pos="{numbers(*self.rng.uniform(-0.03, 0.03, 3))}"{self.orientation()}'
        if with_childclass:
            attributes += self.childclass(0.5)
        return f"<frame {attributes}>{text}</frame>"

    def xml(self):
        r = self.rng
        compiler = "<compiler"
        if self.angle:
            compiler += f' angle="{self.angle}"'
        if self.eulerseq != "xyz" or r.random() < 0.5:
            compiler += f' eulerseq="{self.eulerseq}"'
        compiler += "/>"
        palm = self.new_body()
        position = numbers(*r.uniform(-0.1, 0.1, 3))
        text = f'<body name="{palm}" pos="{position}"{self.orientation()}{self.childclass(0.3)}>'
        text += '<geom type="box" size="0.04 0.04 0.01"/>'
        if r.random() < 0.2:  # the wrist: a joint of the root body, which the engine drops
            text += f'<joint name="wrist" type="slide" axis="1 0 0" ref="{NUMBER(r.uniform(-0.1, 0.1))}"/>'
            text += MJCF_INERTIAL
        for _ in range(r.integers(1, 4)):
            text += self.in_frame(self.body(1), 0.3)
        text += "</body>"
        # The root body inside frames under the worldbody: their placements compose with its own.
        text = self.in_frame(self.in_frame(text, 0.3), 0.3)
        return (
            f'<mujoco model="synthetic">\n{compiler}\n{self.defaults()}'
            f"<worldbody>\n{text}\n</worldbody>\n</mujoco>\n"
        )


@pytest.mark.parametrize("index", range(40), ids=lambda i: f"mjcf{i:02d}")
def test_synthetic_mjcf_hands_agree_with_mujoco(tmp_path, index):
    require_mujoco()
    rng = np.random.default_rng([2, index])
    while True:
        generator = SyntheticMjcf(rng)
        text = generator.xml()
        if generator.joint_count:  # a hand needs a finger
            break
    path = tmp_path / f"mjcf{index:02d}.xml"
    path.write_text(text)
    label = f"synthetic MJCF {index} ({path})"
    reference = MujocoReference(mujoco.MjModel.from_xml_path(str(path)))
    hand = {"mjcf": str(path)}
    description = hand_report(tmp_path, f"mjcf{index:02d}", hand)["hand"]
    joints = description["joints"]
    model = reference.model
    hand_joints = [
        mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j)
        for j in range(model.njnt)
        if model.jnt_bodyid[j] != ROOT_BODY
    ]
    assert joints == hand_joints, f"{label}: q order {joints}, MuJoCo's qpos order {hand_joints}"
    limits = np.array(description["limits"], float)
    for name, engine_range in zip(joints, limits):
        j = reference.joint(name)
        if model.jnt_limited[j]:
            mujoco_range = model.jnt_range[j] * (1000.0 if reference.is_slide(name) else 1.0)
            assert np.abs(mujoco_range - engine_range).max() <= TOLERANCE, (
                f"{label}: joint {name} limits {engine_range.tolist()}, MuJoCo's {mujoco_range.tolist()}"
            )
    tips = fingertip_links(label, description, reference)
    for sample in range(3):
        q = random_q(rng, reference, joints, limits, outside=sample > 0)
        contacts = [{"finger": i, "tip": True, "type": "hard_finger"} for i in range(len(tips))]
        contacts += [{"link": body, "point": random_point(rng), "type": "hard_finger"} for body in generator.bodies]
        pose = random_pose(rng) if sample == 1 else None
        check_against_mujoco(
            tmp_path, f"mjcf{index:02d}-q{sample}", hand, reference, joints, q, contacts, tips + generator.bodies, pose
        )


# ----------------------------------------------------------------------------- (c) synthetic URDF


def synthetic_urdf(rng):
    """A random URDF hand: 1-3 fingers of 1-5 joints from `base`, now and then a fixed side
    link, same-kind mimics; links and joints in shuffled document order. Returns the text,
    the links, the movable joints in document order and {follower: (leader, multiplier)}."""
    nonunit_axes = rng.random() < 0.5
    links, joints = ["base"], []
    for _ in range(rng.integers(1, 4)):
        parent = "base"
        for _ in range(rng.integers(1, 6)):
            kind = rng.choice(["revolute"] * 5 + ["continuous", "prismatic", "fixed", "fixed"])
            child = f"l{len(links)}"
            links.append(child)
            joint = {"name": f"j{len(joints)}", "type": kind, "parent": parent, "child": child}
            placement = rng.integers(4)
            if placement == 1:
                joint["origin"] = f'<origin xyz="{numbers(*rng.uniform(-0.05, 0.05, 3))}"/>'
            elif placement > 1:
                joint["origin"] = (
                    f'<origin xyz="{numbers(*rng.uniform(-0.05, 0.05, 3))}" rpy="{numbers(*rng.uniform(-7, 7, 3))}"/>'
                )
            if kind != "fixed":
                if rng.random() >= 0.15:  # else no <axis>: x
                    if rng.random() < 0.3:  # along a coordinate axis, either way
                        axis = np.eye(3)[rng.integers(3)] * rng.choice([-1, 1])
                    else:
                        axis = rng.normal(size=3)
                    axis = axis / np.linalg.norm(axis) * (rng.uniform(0.2, 4) if nonunit_axes else 1.0)
                    joint["axis"] = f'<axis xyz="{numbers(*axis)}"/>'
                if kind != "continuous":
                    scale = 0.05 if kind == "prismatic" else 1.0
                    low = rng.uniform(-1.5, 0.5) * scale
                    high = low + rng.uniform(0.1, 2) * scale
                    joint["limit"] = f'<limit lower="{NUMBER(low)}" upper="{NUMBER(high)}" effort="1" velocity="1"/>'
            joints.append(joint)
            if rng.random() < 0.15:  # a fixed side link (a sensor)
                side = f"l{len(links)}"
                links.append(side)
                joints.append(
                    {
                        "name": f"j{len(joints)}",
                        "type": "fixed",
                        "parent": child,
                        "child": side,
                        "origin": f'<origin xyz="{numbers(*rng.uniform(-0.02, 0.02, 3))}" '
                        f'rpy="{numbers(*rng.uniform(-3, 3, 3))}"/>',
                    }
                )
            parent = child
    movable = [j for j in joints if j["type"] != "fixed"]
    if not movable:  # a hand needs a finger
        return synthetic_urdf(rng)
    mimics = {}
    for follower in movable:
        leaders = [
            j
            for j in movable
            if j is not follower
            and j["name"] not in mimics
            and follower["name"] not in {leader for leader, _ in mimics.values()}
            and (j["type"] == "prismatic") == (follower["type"] == "prismatic")
        ]
        if leaders and rng.random() < 0.2:
            leader = leaders[rng.integers(len(leaders))]
            multiplier = float(NUMBER(rng.uniform(-2, 2)))  # the value the file holds
            mimics[follower["name"]] = (leader["name"], multiplier)
            offset = NUMBER(rng.uniform(-0.5, 0.5))
            follower["mimic"] = f'<mimic joint="{leader["name"]}" multiplier="{NUMBER(multiplier)}" offset="{offset}"/>'
    elements = [f'<link name="{link}">{URDF_INERTIAL}</link>' for link in links]
    for j in joints:
        elements.append(
            f'<joint name="{j["name"]}" type="{j["type"]}">{j.get("origin", "")}'
            f'<parent link="{j["parent"]}"/><child link="{j["child"]}"/>'
            f'{j.get("axis", "")}{j.get("limit", "")}{j.get("mimic", "")}</joint>'
        )
    rng.shuffle(elements)
    document_order = [e.split('"')[1] for e in elements if e.startswith("<joint") and 'type="fixed"' not in e]
    text = '<?xml version="1.0"?>\n<robot name="synthetic">\n' + "\n".join(elements) + "\n</robot>\n"
    return text, links, document_order, mimics


@pytest.mark.parametrize("index", range(30), ids=lambda i: f"urdf{i:02d}")
def test_synthetic_urdf_hands_agree_with_mujoco(tmp_path, index):
    require_mujoco()
    rng = np.random.default_rng([3, index])
    text, links, document_order, mimics = synthetic_urdf(rng)
    path = tmp_path / f"urdf{index:02d}.urdf"
    path.write_text(text)
    label = f"synthetic URDF {index} ({path})"
    hand = {"urdf": str(path)}
    report = hand_report(tmp_path, f"urdf{index:02d}", hand)
    description = report["hand"]
    reference = mujoco_reference(tmp_path, f"urdf{index:02d}", hand)
    joints = description["joints"]
    assert joints == document_order, f"{label}: q order {joints}, document order {document_order}"
    # The default synergy matrix is the mimic coupling: a follower's row is its multiplier
    # times its leader's (same kinds here, so no unit factor).
    independent = [name for name in joints if name not in mimics]
    expected_synergies = np.zeros((len(joints), len(independent)))
    for row, name in enumerate(joints):
        leader, multiplier = mimics.get(name, (name, 1.0))
        expected_synergies[row, independent.index(leader)] = multiplier
    synergies = np.array(report["S"], float)
    assert synergies.shape == expected_synergies.shape and np.abs(synergies - expected_synergies).max() <= TOLERANCE, (
        f"{label}: S {synergies.tolist()}, from the mimics {expected_synergies.tolist()}"
    )
    limits = np.array(description["limits"], float)
    tips = fingertip_links(label, description, reference)
    for sample in range(3):
        q = random_q(rng, reference, joints, limits, outside=sample > 0)
        contacts = [{"finger": i, "tip": True, "type": "hard_finger"} for i in range(len(tips))]
        contacts += [{"link": link, "point": random_point(rng), "type": "hard_finger"} for link in links]
        pose = random_pose(rng) if sample == 1 else None
        scene_name = f"urdf{index:02d}-q{sample}"
        check_against_mujoco(tmp_path, scene_name, hand, reference, joints, q, contacts, tips + links, pose)


# ----------------------------------------------------------------------------- (d) couplings across units


def urdf_link(name):
    return f'<link name="{name}">{URDF_INERTIAL}</link>'


def urdf_joint(name, kind, parent, child, origin, axis, mimic=""):
    limit = {"revolute": (-1, 1), "prismatic": (-0.02, 0.03)}[kind]
    return (
        f'<joint name="{name}" type="{kind}"><origin {origin}/><parent link="{parent}"/><child link="{child}"/>'
        f'<axis xyz="{axis}"/><limit lower="{limit[0]}" upper="{limit[1]}" effort="1" velocity="1"/>{mimic}</joint>'
    )


def coupled_urdf(first, second, multiplier):
    """base -first-> a -second (mimics first)-> b -r3-> c, with turned origins."""
    return (
        '<?xml version="1.0"?>\n<robot name="coupled">\n'
        + "\n".join(
            [
                urdf_link("base"),
                urdf_link("a"),
                urdf_link("b"),
                urdf_link("c"),
                urdf_joint("first", first, "base", "a", 'xyz="0.01 0.02 0.03" rpy="0.3 -0.4 0.5"', "0 0.6 0.8"),
                urdf_joint(
                    "second",
                    second,
                    "a",
                    "b",
                    'xyz="0.04 0 0.01" rpy="-1 0.2 2"',
                    "1 0 0",
                    f'<mimic joint="first" multiplier="{multiplier}" offset="0.002"/>',
                ),
                urdf_joint("r3", "revolute", "b", "c", 'xyz="0.03 0.01 0" rpy="0 0 0.7"', "0 0.6 0.8"),
            ]
        )
        + "\n</robot>\n"
    )


def coupled_mjcf(first, second, multiplier):
    """palm > a (joint first) > b (joint second, coupled to first) > c (hinge r3)."""
    def joint(name, kind, axis):
        limit = "-1 1" if kind == "hinge" else "-0.02 0.03"
        return f'<joint name="{name}" type="{kind}" axis="{axis}" pos="0.005 0 0" range="{limit}"/>'

    return f"""<mujoco model="coupled"><compiler angle="radian"/>
  <worldbody><body name="palm" pos="0.1 -0.05 0.02" euler="0.1 0.2 0.3">
    <body name="a" pos="0.01 0.02 0.03" euler="0.3 -0.4 0.5">{MJCF_INERTIAL}{joint("first", first, "0 0.6 0.8")}
      <body name="b" pos="0.04 0 0.01" euler="-1 0.2 2">{MJCF_INERTIAL}{joint("second", second, "1 0 0")}
        <body name="c" pos="0.03 0.01 0" euler="0 0 0.7">{MJCF_INERTIAL}{joint("r3", "hinge", "0 0.6 0.8")}</body>
      </body>
    </body>
  </body></worldbody>
  <equality><joint joint1="second" joint2="first" polycoef="0.002 {multiplier} 0 0 0"/></equality>
</mujoco>
"""


# (format, leader kind, follower kind, multiplier in the file's units, S entry in mm and rad)
COUPLINGS = [
    ("urdf", "revolute", "prismatic", 0.01, 10.0),  # 0.01 m/rad = 10 mm/rad
    ("urdf", "prismatic", "revolute", 20.0, 0.02),  # 20 rad/m = 0.02 rad/mm
    ("mjcf", "hinge", "slide", 0.01, 10.0),
    ("mjcf", "slide", "hinge", 20.0, 0.02),
]


@pytest.mark.parametrize(
    "description_format, leader_kind, follower_kind, multiplier, synergy_entry",
    COUPLINGS,
    ids=[f"{c[0]}-{c[2]}-follows-{c[1]}" for c in COUPLINGS],
)
def test_couplings_across_units_agree_with_mujoco(
    tmp_path, description_format, leader_kind, follower_kind, multiplier, synergy_entry
):
    require_mujoco()
    label = f"{description_format}: {follower_kind} 'second' follows {leader_kind} 'first' with multiplier {multiplier}"
    text = (coupled_urdf if description_format == "urdf" else coupled_mjcf)(leader_kind, follower_kind, multiplier)
    path = tmp_path / f"coupled.{'urdf' if description_format == 'urdf' else 'xml'}"
    path.write_text(text)
    hand = {description_format: str(path)}
    reference = mujoco_reference(tmp_path, "coupled", hand)
    joints = ["first", "second", "r3"]
    slide = {name: reference.is_slide(name) for name in joints}
    links = ["a", "b", "c"]

    def engine_q(z):
        """q (mm, rad) of the independent joints z = (first, r3) with 'second' coupled as the
        file says, in the file's units (m, rad): second = multiplier * first + 0.002."""
        first_file = z[0] / 1000.0 if slide["first"] else z[0]
        second_file = multiplier * first_file + 0.002
        return [z[0], second_file * 1000.0 if slide["second"] else second_file, z[1]]

    z0 = np.array([0.4 if not slide["first"] else 7.0, -0.3])
    contacts = [{"link": link, "point": [5.0, -3.0, 8.0], "type": "hard_finger"} for link in links]
    scene = {"version": 1, "hand": hand, "q": engine_q(z0), "contacts": contacts}
    report, scene_path = analyze(tmp_path, "coupled", scene)
    assert report["hand"]["joints"] == joints, f"{label}: q order {report['hand']['joints']}"
    synergies = np.array(report["S"], float)
    assert synergies.shape == (3, 2), f"{label}: S {synergies.tolist()}, expected one column per independent joint"
    along_coupling = np.array(report["J"], float) @ synergies

    step = 1e-5  # rad or mm: truncation and round-off both near 1e-9 mm/rad
    finite_difference = np.zeros_like(along_coupling)
    for column in range(len(z0)):
        positions = []
        for sign in (1, -1):
            z = z0.copy()
            z[column] += sign * step
            reference.set_posture(joints, engine_q(z))
            positions.append(np.concatenate([reference.position(c["link"], c["point"]) for c in contacts]))
        finite_difference[:, column] = (positions[0] - positions[1]) / (2 * step)
    error = np.abs(along_coupling - finite_difference)
    worst_row, worst_column = np.unravel_index(np.argmax(error), error.shape)
    assert error.max() <= COUPLING_TOLERANCE, (
        f"{label} (scene {scene_path}): J S column {worst_column} at contact on {links[worst_row // 3]!r}: "
        f"engine {along_coupling[:, worst_column].round(6).tolist()}, "
        f"MuJoCo's central difference {finite_difference[:, worst_column].round(6).tolist()} "
        f"(off by {error.max():.3g}); "
        f"the engine's S column {synergies[:, worst_column].tolist()}"
    )
    # The independent check passed; the entry itself, in the engine's units:
    expected_synergies = np.array([[1.0, 0.0], [synergy_entry, 0.0], [0.0, 1.0]])
    assert np.abs(synergies - expected_synergies).max() <= 1e-12, (
        f"{label}: S {synergies.tolist()}, expected {expected_synergies.tolist()} (q in mm and rad)"
    )
