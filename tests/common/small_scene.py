"""The small scene of the reliability tests (check_hostile_inputs.py, check_outputs_under_faults.py)."""

# A small scene whose pipeline runs in seconds: a 45 degree sector of a steel
# tube round a charge, 10 mm elements, 3 us.
BASE = """
[scene]
name = "hostile"
seed = 1

[[part]]
name = "casing"
material = "armco_iron"
inner_radius = "20 mm"
outer_radius = "30 mm"
z_min = "0 mm"
z_max = "40 mm"
velocity = [0.0, 0.0, 0.0]

[[part]]
name = "charge"
material = "composition_b"
outer_radius = "20 mm"
z_min = "0 mm"
z_max = "40 mm"

[explosive]
initiation_point = [0.0, 0.0, 0.0]

[mesh]
size = "10 mm"
wall_elements = 1

[domain]
kind = "sector"
sector_angle = "45 deg"

[solver]
end_time = "3 us"

[fracture]
enabled = true
min_scaled_jacobian = 0.05
"""
