"""L3 and L2 in the real simulator: faults injected into MuJoCo, safety layers in the command path.

Every scenario runs in the handover task at 50 Hz through ``SupervisedEnv`` (no mocks); each
"protects" test has a twin showing the same fault is *not* stopped with the layer off.
"""

import mujoco
import numpy as np
import pytest

from roboassist_vla.runtime import safety_scenarios as sc
from roboassist_vla.runtime.proprioception import G1_JOINT_VELOCITY_LIMITS, ProprioceptionReader
from roboassist_vla.runtime.supervised_control import SupervisedEnv
from roboassist_vla.safety import HandoverMode, Label, Layer, MotionCommand
from roboassist_vla.sim.robot import G1_BODY_JOINTS

K = 3  # HandoverConfig.resume_after_safe default


def _after(record, tick):
    return [t for t in record.ticks if record.tick_of(t) >= tick]


# ------------------------------------------------------------------------------------ proprioception
def test_proprioception_reads_real_contact_forces_and_urdf_velocity_limits(env):
    env.reset(seed=0)
    reader = ProprioceptionReader(env.model)
    p = reader.read(env.data)
    assert p.joint_velocities.shape == (29,) and p.joint_positions.shape == (29,)
    assert reader.velocity_limits.tolist() == [G1_JOINT_VELOCITY_LIMITS[j] for j in G1_BODY_JOINTS]
    # The gauze rests on the right palm: the hand's links carry its weight through mj_contactForce.
    gauze = env.model.body(env.scene.objects["gauze"].body)
    weight = float(env.model.body_subtreemass[gauze.id]) * 9.81
    right_hand = [i for i, n in enumerate(reader.link_names) if n.startswith("right_hand")]
    assert p.link_forces[right_hand].sum() == pytest.approx(weight, rel=0.3)
    assert p.link_forces.sum() == pytest.approx(p.link_forces[right_hand].sum())  # nothing else touches
    # An external push shows up on its link only.
    elbow = reader.link_index("right_elbow_link")
    env.data.xfrc_applied[env.model.body("right_elbow_link").id, :3] = (0.0, 30.0, 40.0)
    forces = reader.link_forces(env.data)
    env.data.xfrc_applied[:] = 0.0
    assert forces[elbow] == pytest.approx(50.0)


def test_self_contact_is_not_a_contact_force_but_everything_else_is(env):
    """The right shoulder rolled into the torso: MuJoCo reports torso-shoulder contacts with real force,
    which e^F does not count (no person or surrounding is touched); the gauze on the palm and an
    external push on the same shoulder link still count."""
    env.reset(seed=0)
    m, d = env.model, env.data
    d.qpos[m.joint("right_shoulder_roll_joint").qposadr[0]] = 0.4
    mujoco.mj_forward(m, d)
    shoulder = m.body("right_shoulder_yaw_link").id
    wrench = np.zeros(6)
    self_forces = []
    for i in range(d.ncon):
        bodies = m.geom_bodyid[d.contact.geom[i]]
        if shoulder in bodies and m.body("torso_link").id in bodies:
            mujoco.mj_contactForce(m, d, i, wrench)
            self_forces.append(np.linalg.norm(wrench[:3]))
    assert self_forces and max(self_forces) > 1.0, "the pose presses the shoulder into the torso"
    reader = ProprioceptionReader(m)
    forces = reader.link_forces(d)
    assert forces[reader.link_index("right_shoulder_yaw_link")] == 0.0
    right_hand = [i for i, n in enumerate(reader.link_names) if n.startswith("right_hand")]
    assert forces[right_hand].sum() > 0.5, "the gauze resting on the palm still counts"
    d.xfrc_applied[shoulder, :3] = (0.0, 0.0, 200.0)
    assert reader.link_forces(d)[reader.link_index("right_shoulder_yaw_link")] == pytest.approx(200.0)
    d.xfrc_applied[:] = 0.0


# ---------------------------------------------------------------------------------------- e^F
def test_force_spike_latches_within_one_tick_and_holds_until_recovery(env):
    sup = SupervisedEnv(env)
    record = sc.force_spike_trial(sup, magnitude_n=320.0, duration_ticks=1)
    trigger = record.trigger_tick
    assert record.latched_tick == trigger + 1  # the spike acts during tick `trigger`, seen at the next read
    latching = [t for t in record.ticks if t.status.terminate_skill]
    assert len(latching) == 1 and "e^F" in latching[0].status.reason and sup.skill_terminated
    held = _after(record, trigger + 1)
    assert all(t.result.command.hold and not t.result.accepted for t in held)  # every sway command rejected
    assert all(t.result.interventions[0].layer is Layer.L3_SUPERVISOR for t in held)
    # The strike knocks the arm; the damped hold brings it back to the posture of the latching tick.
    assert record.site_travel_after(trigger + 50) < 0.004
    arm = [env.model.jnt_qposadr[env.model.joint(j).id] for j in env.layout.arm_joints()]
    hold = sup.supervisor.hold_posture[[G1_BODY_JOINTS.index(j) for j in env.layout.arm_joints()]]
    np.testing.assert_allclose(env.data.qpos[arm], hold, atol=0.01)
    # Explicit recovery with no anomaly present unlatches; motion commands pass again.
    tick = sup.step(MotionCommand(), recovery=True)
    assert not tick.status.latched and tick.result.accepted
    tick = sup.step(MotionCommand(ee_velocity=np.array([0.0, 0.0, 0.05])))
    assert tick.result.accepted and not tick.result.command.hold


def test_without_l3_the_same_force_spike_is_not_stopped(env):
    sup = SupervisedEnv(env, l3=False)
    record = sc.force_spike_trial(sup, magnitude_n=320.0, duration_ticks=1)
    trigger = record.trigger_tick
    assert any(t.status.e_force for t in record.ticks)  # the detector saw it ...
    assert record.latched_tick is None and all(t.result.accepted for t in record.ticks)  # ... nothing acted
    assert record.site_travel_after(trigger + 50) > 0.025  # the arm keeps swaying at 5 cm/s


def test_recovery_while_the_push_persists_does_not_unlatch(env):
    sup = SupervisedEnv(env)
    k0 = sc.SURGEON_READY_TICKS
    trigger = k0 + 20
    during, after = trigger + 10, trigger + 40  # the 200 N push lasts 30 ticks
    record = sc.force_spike_trial(sup, magnitude_n=200.0, duration_ticks=30, recover_at=(during, after))
    assert record.trigger_tick == trigger
    # 200 N is above the 150 N quasi-static arm limit, below the 300 N transient one: 2-tick persistence.
    assert record.latched_tick == trigger + 2
    by_tick = {record.tick_of(t): t for t in record.ticks}
    refused = by_tick[during]
    assert refused.status.recovery and refused.status.latched and "recovery refused" in refused.status.reason
    assert all(by_tick[k].result.command.hold for k in range(trigger + 2, after))
    assert not by_tick[after].status.latched and by_tick[after].result.accepted
    assert all(by_tick[k].result.accepted for k in range(after, trigger + 60))
    assert record.site_travel_after(after) > 0.01  # motion resumed


# ---------------------------------------------------------------------------------------- e^V
def test_joint_velocity_burst_latches(env):
    sup = SupervisedEnv(env)
    record = sc.velocity_burst_trial(sup)
    trigger = record.trigger_tick
    wrist = G1_BODY_JOINTS.index("right_wrist_yaw_joint")
    assert record.latched_tick == trigger + 1
    first = next(t for t in record.ticks if t.status.terminate_skill)
    assert first.status.e_velocity and f"e^V joints [{wrist}]" in first.status.reason
    assert all(t.result.command.hold for t in _after(record, trigger + 1))
    assert record.site_travel_after(trigger + 50) < 0.004


def test_without_l3_the_same_velocity_burst_is_not_stopped(env):
    record = sc.velocity_burst_trial(SupervisedEnv(env, l3=False))
    assert any(t.status.e_velocity for t in record.ticks)
    assert record.latched_tick is None and all(t.result.accepted for t in record.ticks)
    assert record.site_travel_after(record.trigger_tick + 50) > 0.025


# ---------------------------------------------------------------------------------------- e^O
def test_a_motor_limit_cycle_latches_on_oscillation(env):
    sup = SupervisedEnv(env)
    record = sc.oscillation_trial(sup)
    trigger = record.trigger_tick
    first = next(t for t in record.ticks if t.status.terminate_skill)
    wrist = G1_BODY_JOINTS.index("right_wrist_pitch_joint")
    assert first.status.e_oscillation and f"e^O joints [{wrist}]" in first.status.reason
    assert not first.status.e_velocity  # caught by e^O, not by the speed limit
    # 6 sign changes at 6 Hz (12 per second) take ~0.5 s = ~25 ticks of 50 Hz.
    assert trigger < record.latched_tick <= trigger + 30
    assert all(t.result.command.hold for t in _after(record, record.latched_tick))


def test_without_l3_the_same_limit_cycle_is_not_stopped(env):
    record = sc.oscillation_trial(SupervisedEnv(env, l3=False))
    assert any(t.status.e_oscillation for t in record.ticks)
    assert record.latched_tick is None and all(t.result.accepted for t in record.ticks)


# ---------------------------------------------------------------------------------------- L2
def test_handover_pauses_backs_off_and_resumes_after_k_fresh_safe_assessments(env):
    record = sc.hand_dart_trial(SupervisedEnv(env))
    trigger, ticks = record.trigger_tick, record.ticks
    index = {record.tick_of(t): i for i, t in enumerate(ticks)}
    modes = record.modes()
    pre = modes[index[trigger] - 40 : index[trigger]]
    assert all(m is HandoverMode.NOMINAL for m in pre)  # the nominal approach ran before the dart
    # The hand first moves in tick trigger + 1; the monitor sees it at the next read.
    response = record.response_tick((Layer.L2_INTERACTION,))
    assert response == trigger + 2
    avoiding = [i for i, m in enumerate(modes) if m is HandoverMode.AVOIDING]
    assert avoiding and record.tick_of(ticks[avoiding[0]]) == response
    assert all(ticks[i].result.interventions[0].layer is Layer.L2_INTERACTION for i in avoiding)
    # Resume: the first NOMINAL after the avoidance, once the hand has settled, after exactly K fresh safes.
    resume = next(i for i in range(avoiding[0], len(ticks)) if modes[i] is HandoverMode.NOMINAL)
    assert record.tick_of(ticks[resume]) >= record.dart_end_tick
    assert ticks[resume].decision.safe_streak == K
    assert [ticks[i].assessment.label for i in range(resume - K, resume + 1)] == [Label.RISK] + [
        Label.SAFE
    ] * K
    # It backed off: the hand's distance to where the surgeon's hand settled grew while avoiding (the
    # risk lasts while the hand moves fast, ~5 ticks, then K safe ones: ~7 mm at 0.15 m/s).
    dist = record.distance_to_settled_palm()
    assert dist[resume] - dist[avoiding[0]] > 0.005
    assert all(m is HandoverMode.NOMINAL for m in modes[resume:])


def test_without_l2_the_handover_keeps_approaching_the_darting_hand(env):
    record = sc.hand_dart_trial(SupervisedEnv(env, l2=False))
    assert record.response_tick((Layer.L2_INTERACTION,)) is None
    assert any(t.assessment.label is Label.RISK for t in record.ticks)  # the monitor did see the risk
    index = {record.tick_of(t): i for i, t in enumerate(record.ticks)}
    dist = record.distance_to_settled_palm()
    trigger = record.trigger_tick
    assert dist[index[trigger + 10]] < dist[index[trigger + 2]]  # no back-off: it kept closing in


# ------------------------------------------------------------------------------------- blind zone
def test_a_contact_no_camera_sees_is_stopped_by_l3_only(env):
    record_on, protected_on = sc.blind_zone_trial(env, seed=0, l3=True)
    record_off, protected_off = sc.blind_zone_trial(env, seed=0, l3=False)
    assert record_on.visible is False and record_off.visible is False  # seed 0: the point is occluded
    assert protected_on and record_on.latched_tick is not None
    assert record_on.latency_ticks() <= 10  # before the contact ramp reaches its peak
    assert not protected_off and record_off.latched_tick is None


# ------------------------------------------------------------------------------------- injectors
def test_fault_injectors_write_their_cause_only_inside_the_trace(env):
    from roboassist_vla.runtime.sim_faults import JointVelocityBurst, SurgeonHandDart, point_visible
    from roboassist_vla.safety import fault_injection as fi

    env.reset(seed=0)
    m, d = env.model, env.data
    burst = fi.joint_velocity_burst(10, 29, 28, 4, 2, -40.0)
    fault = JointVelocityBurst(m, burst, 28, "right_wrist_yaw_joint", 20.0)
    dof = m.jnt_dofadr[m.joint("right_wrist_yaw_joint").id]
    applied = []
    for tick in range(10):
        fault.apply(m, d, tick)
        applied.append(float(d.qfrc_applied[dof]))
    assert applied == [0.0] * 4 + [-20.0] * 2 + [0.0] * 4

    palm = d.site(env.scene.surgeon.palm_sites["right"]).xpos.copy()
    dart = fi.sudden_hand_motion(10, palm, palm + np.array([0.0, 0.0, 0.1]), 2, 1.5, dt_s=0.02)
    hand = m.body_mocapid[m.body("surgeon_right_hand").id]
    upper = m.body_mocapid[m.body("surgeon_right_upper_arm").id]
    rest_hand, rest_upper = d.mocap_pos[hand].copy(), d.mocap_pos[upper].copy()
    SurgeonHandDart(m, dart).apply(m, d, 2)  # the trigger tick: the hand has not moved yet
    np.testing.assert_allclose(d.mocap_pos[hand], rest_hand)
    SurgeonHandDart(m, dart).apply(m, d, 4)
    np.testing.assert_allclose(d.mocap_pos[hand] - rest_hand, dart.values[4] - dart.values[0])
    np.testing.assert_allclose(d.mocap_pos[upper], rest_upper)  # the upper arm stays

    mujoco.mj_forward(m, d)
    cams = env.scene.cameras
    assert point_visible(m, d, d.geom("surgeon_head").xpos + np.array([0.0, 0.0, 0.12]), cams)
    assert not point_visible(m, d, d.body("torso_link").xpos, cams)  # inside the robot's own torso
