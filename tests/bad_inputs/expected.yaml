# Each bad input and the message it must give (exit code 2, no traceback, no output).
# command: plan (default); score or verify (the file is a grasps file, against scenarios/bulb.yaml);
# verify-scenario (the bulb's plan verified against the file); hand (grasp hand on the URDF, with
# args); init-hand / init-object (grasp init with the file as the hand, on the shipped mug, or as
# the object, with the shipped Allegro hand).
approach_zero.yaml:
  message: approach must not be the zero vector
axis_empty.yaml:
  message: the axis has no values
axis_reversed.yaml:
  message: '''to'' (0.0) must not be less than ''from'''
beta_reversed.yaml:
  message: 'hand.fingers[0].beta: lo must be less than hi'
box_lower_above_upper.yaml:
  message: 'component 0: lower (2.0) exceeds upper (1.0)'
constant_infinite.yaml:
  message: 'constants.R0: evaluates to inf, not a finite number'
constant_reserved.yaml:
  message: 'constants.pi: the name is reserved'
coupling_missing_finger.yaml:
  message: coupling names finger 'f4'
coupling_negative_tolerance.yaml:
  message: 'hand.coupling.tolerance: Input should be greater than or equal to 0'
duplicate_finger_names.yaml:
  message: finger names must be unique
duplicate_key.yaml:
  message: duplicate key 'H0'
duplicate_part_names.yaml:
  message: part names must be unique
duplicate_task_names.yaml:
  message: task names must be unique
edges_two.yaml:
  message: 'friction.default.edges: Input should be greater than or equal to 3'
empty.yaml:
  command: plan
  message: the file is empty
finger_named_palm.yaml:
  message: '''palm'' is reserved'
force_limit_zero.yaml:
  message: 'friction.default.force_limit: Input should be greater than 0'
friction_unknown_contact.yaml:
  message: '''thumb'', which is neither a finger nor ''palm'''
frustum_no_radius.yaml:
  message: at least one circle must have a radius greater than 0
frustum_same_heights.yaml:
  message: different heights
grasps_bad_syntax.json:
  command: score
  message: JSON syntax error
grasps_duplicate_ids.yaml:
  command: score
  message: ids must be unique
grasps_empty_contacts.yaml:
  command: score
  message: at least 1 item
grasps_nan_point.yaml:
  command: score
  message: must be finite numbers
grasps_negative_mu.yaml:
  command: score
  message: 'grasps[0].contacts[0].mu: Input should be greater than or equal to 0'
grasps_no_contacts.yaml:
  command: score
  message: 'grasps[0].contacts: required field is missing'
grasps_no_grasps.yaml:
  command: score
  message: at least 1 item
grasps_normal_not_unit.yaml:
  command: score
  message: normal must be a unit vector
grasps_other_scenario.yaml:
  command: score
  message: made for another scenario
grasps_unknown_key.yaml:
  command: score
  message: unknown key; did you mean 'normal'?
grid_too_large.yaml:
  message: this plan is large
joint_axis_two_numbers.yaml:
  message: hand.fingers[0].joints[0].axis
joint_axis_zero.yaml:
  message: axis must not be the zero vector
joint_samples_too_few.yaml:
  message: 'search.joint_samples: Input should be greater than or equal to 8'
joint_type_unknown.yaml:
  message: Input should be 'revolute', 'prismatic' or 'fixed'
missing_object.yaml:
  message: 'object: required field is missing'
mu_negative.yaml:
  message: 'friction.default.mu: Input should be greater than or equal to 0'
negative_extension.yaml:
  message: 'object.parts[1].extension: Input should be greater than or equal to 0'
part_kind_unknown.yaml:
  message: does not match any of the expected tags
period_zero.yaml:
  message: 'tasks[0].period: Input should be greater than 0'
placement_missing_part.yaml:
  message: on part 'nose'
placement_wrong_part_kind.yaml:
  message: needs a sphere part
plane_x_axis_parallel.yaml:
  message: x_axis must not be parallel to outward_normal
polytope_flat.yaml:
  message: span no volume
polytope_three_vertices.yaml:
  message: at least 4 items
samples_text.yaml:
  message: 'tasks[0].samples: Input should be a valid integer'
samples_zero.yaml:
  message: 'tasks[0].samples: Input should be greater than or equal to 1'
sphere_negative_radius.yaml:
  message: 'object.parts[0].radius: Input should be greater than 0'
sphere_radius_boolean.yaml:
  message: expected a number, found the boolean True
sphere_radius_infinite.yaml:
  message: expected a finite number
sphere_zero_radius.yaml:
  message: 'object.parts[0].radius: Input should be greater than 0'
step_zero.yaml:
  message: 'placements[0].latitude.step: Input should be greater than 0'
tip_radius_zero.yaml:
  message: 'hand.fingers[0].tip.radius: Input should be greater than 0'
top_level_list.yaml:
  command: plan
  message: expected a mapping at the top level
unknown_top_key.yaml:
  message: unknown key; did you mean 'name'?
wrench_attribute.yaml:
  message: unexpected character '.'
wrench_five_components.yaml:
  message: tasks[0].wrench
wrench_injection.yaml:
  message: unexpected character
wrench_too_long.yaml:
  message: longer than 2000 characters
wrench_unknown_function.yaml:
  message: unknown function 'gamma'
wrench_unknown_name.yaml:
  message: unknown name 'x'
yaml_syntax.yaml:
  message: YAML syntax error
soft_without_torsion.yaml:
  message: 'friction.default: a soft contact needs torsion > 0'
standoff_negative.yaml:
  message: 'placements[0]: standoff distances must be ≥ 0, got from=-5.0'
tip_link_in_chain_hand.yaml:
  message: 'hand.fingers[0].tip_link: unknown key'
urdf_file_missing.yaml:
  message: "no_such_hand.urdf' does not exist"
link_shape_unknown_kind.yaml:
  message: "hand.fingers[0].joints[0].link[0]: Input tag 'cone' found using 'kind' does not match"
urdf_finger_unknown_key.yaml:
  message: "hand.fingers[0].tip_lnk: unknown key; did you mean 'tip_link'?"
urdf_xml_syntax.yaml:
  message: 'XML syntax error'
  file: hands/urdf_xml_syntax.urdf
urdf_unknown_tip_link.yaml:
  message: "no link named 'lefft'; did you mean 'left'?"
urdf_unknown_joint.yaml:
  message: "no joint named 'slide_1'; did you mean"
urdf_root_not_above_tip.yaml:
  message: "root link 'left' is not above link 'right'"
  file: hands/urdf_root_not_above_tip.urdf
urdf_tip_without_collision.yaml:
  message: "tip link 'left' of finger 'left' has no collision geometry"
  file: hands/urdf_tip_without_collision.urdf
urdf_mimic_loop.yaml:
  message: 'mimic joints follow each other in a loop: aux_a -> aux_b -> aux_a'
  file: hands/urdf_mimic_loop.urdf
urdf_beta_outside_limits.yaml:
  message: 'outside its limits [0, 20]'
  file: hands/urdf_beta_outside_limits.urdf
urdf_nan_origin.yaml:
  message: "the origin of joint 'mount' has a non-finite value"
  file: hands/urdf_nan_origin.urdf
urdf_missing_mesh.yaml:
  message: "mesh 'pads/left.stl' of link 'left' not found"
  file: hands/urdf_missing_mesh.urdf
urdf_fixed_joint_driven.yaml:
  message: 'is fixed; only revolute, continuous and prismatic joints can be driven'
mass_and_density.yaml:
  message: 'object: give mass or density, not both'
simulation_finger_too_fast.yaml:
  message: finger_frequency is too high for the time step
verify_no_hand_pose.yaml:
  command: verify
  message: 'grasp 5 has no hand_pose: the simulator puts the hand where the plan did'
verify_pose_not_rigid.yaml:
  command: verify
  message: 'grasp 5: hand_pose.matrix is not a rigid transform'
verify_missing_joints.yaml:
  command: verify
  message: grasp 5 gives no β for finger f1, f2, f3
verify_pose_nan.json:
  command: verify
  message: 'grasp 5: hand_pose.matrix must be 16 finite numbers'
verify_unit_unknown.yaml:
  command: verify-scenario
  message: 'units.length: the simulator needs to know the length unit; ''furlong'' is not one of'
mesh_nan_vertex.yaml:
  message: 'vertex 3 of 4 is not finite (nan, 1.0, 0.0)'
  file: meshes/nan_vertex.obj
mesh_directory.yaml:
  message: 'is a folder, not a mesh file'
mesh_empty_scene.yaml:
  message: holds no triangles (an empty file, or a scene with no geometry)
  file: meshes/empty_scene.gltf
mesh_scale_degenerate.yaml:
  message: 'scaled by 1e-09 is 1e-08 across: too small (or too large) to be a solid'
  file: meshes/cube.stl
mesh_max_vertices_absurd.yaml:
  message: 'object.parts[0].max_vertices: Input should be greater than or equal to 8'
mesh_max_faces_negative.yaml:
  message: 'object.parts[0].decomposition.max_faces: Input should be greater than or equal to 0'
mesh_scale_huge.yaml:
  message: 'scaled by 1e+300 is 1e+301 across: too small (or too large) to be a solid'
  file: meshes/cube.stl
mesh_flat.yaml:
  message: "the mesh's vertices lie in a plane (or on a line): it has no volume"
  file: meshes/flat.obj
batch_unknown_key.yaml:
  command: batch
  message: "objects.scael: unknown key; did you mean 'scale'?"
batch_fit_zero.yaml:
  command: batch
  message: 'batch_fit_zero.yaml:4:16: objects.scale.fit: Input should be greater than 0'
batch_scale_negative.yaml:
  command: batch
  message: 'batch_scale_negative.yaml:4:10: objects.scale: Input should be greater than 0'
batch_convex_unknown.yaml:
  command: batch
  message: "objects.convex: Input should be 'hull' or 'decompose'"
batch_no_match.yaml:
  command: batch
  message: "objects.files ['meshes/**/*.nothing'] matches no file"
batch_list.yaml:
  command: batch
  message: expected a mapping at the top level
batch_template_missing.yaml:
  command: batch
  message: "batch_template_missing.yaml:1:11: template: the scenario"
batch_template_invalid.yaml:
  command: batch
  message: 'gripper_mu_negative.yaml:43:17: friction.default.mu: Input should be greater than or equal to 0'
  file: templates/gripper_mu_negative.yaml
batch_template_part.yaml:
  command: batch
  message: 'bulb.yaml:71:11: placements[0].part: in a batch every object is one mesh part'
  file: ../../scenarios/bulb.yaml
exact_frictionless.yaml:
  message: 'exact_frictionless.yaml:67:12: friction.default: edges: exact needs a friction cone, and a frictionless contact has none'
exact_frictionless_palm.yaml:
  message: 'exact_frictionless_palm.yaml:69:11: friction.contacts.palm: edges: exact needs a friction cone'
edges_not_exact.yaml:
  message: "edges_not_exact.yaml:67:46: friction.default.edges: Input should be 'exact' (found 'exactly')"
motion_inertia_not_definite.yaml:
  message: 'motion_inertia_not_definite.yaml:77:5: tasks[0]: inertia must be positive definite'
motion_unknown_name.yaml:
  message: "motion_unknown_name.yaml:83:16: tasks[0].position[0]: unknown name 'omega'"
motion_units_unknown.yaml:
  message: "motion_units_unknown.yaml:10:17: units.length: motion task 'carry' needs to know the length unit"
torsion_negative.yaml:
  message: "torsion_negative.yaml:67:72: friction.default.torsion: Input should be greater than or equal to 0"
mesh_fidelity_negative.yaml:
  message: 'object.fidelity: Input should be greater than 0'
mesh_fidelity_infinite.yaml:
  message: 'object.fidelity: evaluates to inf, not a finite number'
urdf_frame_nan.yaml:
  message: 'hand.frame.rpy[1]: expected a finite number, found nan'
hand_no_finger.urdf:
  command: hand
  message: 'no finger found below link ''palm'''
hand_two_hands.urdf:
  command: hand
  message: 'carries 2 groups of fingers, as a robot with several hands does; name one hand''s palm link with --root (candidates: ''left_arm_hand_link'', ''right_arm_hand_link'')'
hand_root_not_a_link.urdf:
  command: hand
  args: [--root, palmm]
  message: '--root ''palmm'' is not a link of the URDF; did you mean ''palm'''
init_hand_no_finger.urdf:
  command: init-hand
  message: 'no finger found below link ''palm'''
init_flat_object.obj:
  command: init-object
  message: 'not a solid: its vertices lie in a plane or on a line'
robustness_negative.yaml:
  message: 'robustness.translation: Input should be greater than or equal to 0'
robustness_unknown_key.yaml:
  message: 'robustness.sigma: unknown key'
pulls_grip_above_one.yaml:
  command: verify-scenario
  message: 'simulation.pulls.grip: Input should be less than or equal to 1'
grasps_patch_off_plane.yaml:
  command: score
  message: "patch vertex 4 is 2 off the contact's plane"
grasps_patch_empty.yaml:
  command: score
  message: 'grasps[0].contacts[0].patch: List should have at least 1 item'
grasps_patch_exact.yaml:
  command: score
  message: 'grasp pads: contact 1 is a patch with edges: exact'
patch_gap_negative.yaml:
  message: "patch_gap_negative.yaml:67:61: friction.default.patch_gap: Input should be greater than or equal to 0"
patch_not_a_switch.yaml:
  message: "patch_not_a_switch.yaml:67:57: friction.default.patch: Input should be a valid boolean"
faces_negative.yaml:
  message: "faces_negative.yaml:72:12: placements[0].faces: Input should be greater than or equal to 0"
grasps_shift_not_a_vector.yaml:
  command: score
  message: "grasps_shift_not_a_vector.yaml:4:12: grasps[0].shift[2]: required field is missing"
touch_unknown_finger.yaml:
  message: "touch.fingers names 'thumb', but the fingers are ['f1', 'f2', 'f3']"
touch_too_many.yaml:
  message: 'touch.at_least is 5, but a grasp has at most 4 contacts (3 fingers and the palm): lower it'
scene_table_twice.yaml:
  message: 'give the table a height, or rests: true (not both)'
scene_stable_pose_past_last.yaml:
  message: 'scene_stable_pose_past_last.yaml:77:24: scene.table.stable_pose: the object has'
scene_pregrasp_unknown_finger.yaml:
  message: "scene.pregrasp.little_finger: the hand has no finger 'little_finger': its fingers are f1, f2, f3"
scene_table_normal_zero.yaml:
  message: 'scene.table: normal must not be the zero vector'
friction_unknown_link.yaml:
  message: "friction_unknown_link.yaml:69:24: friction.contacts.f1.link9: friction.contacts has 'f1.link9', which is neither a finger, 'palm' nor a finger's link"
touch_links_not_a_switch.yaml:
  message: "touch_links_not_a_switch.yaml:62:31: hand.touch.links: Input should be a valid boolean"
touch_links_recentre.yaml:
  message: "hand.touch.links: search.recentre re-closes the fingers on their tips alone"
robust_links_palm_plane.yaml:
  message: "hand.palm.contact: robust quality where links touch re-closes the hand as the search does"
scene_body_overlaps.yaml:
  message: "scene.bodies[0]: scene body 'neighbour' overlaps the object's part 'head' by 5: a scene body stands beside the object; move it clear"
scene_approach_not_a_length.yaml:
  message: "scene.approach: unexpected 'cm' at character 4 of '10 cm'"
scene_object_below_table.yaml:
  message: "scene.table.height: the object reaches 8 below the table (its lowest point along the normal is at -28, the table at -20): lower the table to -28, or say rests: true"
compliance_palm.yaml:
  message: "compliance_palm.yaml:69:24: friction.contacts.palm.compliance: only a finger's pad gives"
near_uniform_reachable.yaml:
  message: "near_uniform_reachable.yaml:71:41: placements[0].near_uniform.reachable: Input should be a valid boolean"
simulation_decomposition_threshold.yaml:
  command: verify-scenario
  message: "simulation_decomposition_threshold.yaml:101:30: simulation.decomposition.threshold: Input should be less than or equal to 1"
scenario_latin1.yaml:
  message: 'not UTF-8 text (byte 0xb7 at offset 294): save it as UTF-8'
grasps_latin1.yaml:
  command: score
  message: 'not UTF-8 text (byte 0xe9 at offset'
batch_latin1.yaml:
  command: batch
  message: 'not UTF-8 text (byte 0xe9 at offset'
yaml_tag.yaml:
  message: "could not determine a constructor for the tag '!radius': these files take plain values; remove the tag"
yaml_deep.yaml:
  message: values are nested more than 100 levels deep
yaml_alias_bomb.yaml:
  message: 'its aliases repeat 54,480,987 values, more than 1,000,000'
yaml_alias_loop.yaml:
  message: an alias refers to a value it lies inside
grasps_deep.json:
  command: score
  message: values are nested deeper than Python's JSON reader can follow
hand_joint_loop.urdf:
  command: hand
  args: [--root, palm]
  message: 'close a loop: a URDF is a tree'
hand_two_parents.urdf:
  command: hand
  message: 'link ''b'' is the child of joints ''j1'' and ''j2'': a URDF is a tree, each link has one parent joint'
hand_unknown_link.urdf:
  command: hand
  message: 'joint ''j2'' names the link ''tip'', which the URDF does not have'
task_wrench_log.yaml:
  message: "tasks[0].wrench[0]: 'log(t)' is -inf at t = 0 (sample 0, one of 1): every sample of a task's wrench must be a finite number"
task_wrench_sqrt.yaml:
  message: "tasks[0].wrench[0]: 'sqrt(t-2)' is nan at t = 0 (sample 0, one of 200)"
motion_not_finite.yaml:
  message: "tasks[0]: the motion's wrench is not finite at t = 0 (sample 0, one of 1)"
friction_edges_too_many.yaml:
  message: 'friction.default.edges: Input should be less than or equal to 256 (found 100000000)'
placements_axis_too_fine.yaml:
  message: "placements[0]: this family asks for 3.77e+16 placements (its axes' values multiplied), more than the 10,000,000 that can be built"
refine_no_outward_normal.yaml:
  message: 'search.refine: refines outward_normal placements, and this scenario has none'
refine_unknown_task.yaml:
  message: "search.refine.tasks[1]: no task 'c': the tasks are ['a', 'b']"
refine_angle_too_wide.yaml:
  message: "search.refine.angle: Input should be less than or equal to 0.8 (found '2*pi')"
ellipsoid_latitude_past_pole.yaml:
  message: "object.parts[0].latitude.lo: Input should be greater than or equal to -1.5707963267948966 (found '-pi')"
