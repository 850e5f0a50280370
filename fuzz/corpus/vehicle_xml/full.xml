<?xml version="1.0"?>
<!-- c -->
<aev-vehicle id="seed">
 <body mass_kg="1200.5" wheel_radius_m="0.3" frontal_area_m2="2" drag_coefficient="0.3" rolling_f0="0.01" rolling_f1="0.002" rolling_f4="0.0004" air_density_kg_m3="1.2" rotating_mass_factor="1.05" gravity_mps2="9.81"/>
 <transmission gear_ratio="4.5" efficiency="0.9"/>
 <motor max_torque_nm="300" rated_torque_nm="150" max_power_w="1.2e5" rated_power_w="60000" rated_speed_rpm="4500" max_speed_rpm=" 12000 " efficiency="0.92" regen_max_torque_nm="200" regen_max_power_w="50000"/>
 <battery capacity_ah="60" nominal_voltage_v="400" internal_resistance_ohm="0.05" soc_initial="0.8" soc_min="0.2" soc_max="0.95" coulombic_efficiency="0.98" max_discharge_current_a="300" max_charge_current_a="120" min_voltage_v="280" max_voltage_v="420"/>
 <brakes max_friction_force_n="5000" regen_efficiency="0.7" regen="false" regen_fade_low_mps="1" regen_fade_high_mps="3" full_pedal_decel_mps2="8"/>
 <auxiliary power_w="350"/>
 <charger efficiency="0.9"/>
 <driver kp_per_mps="2" ki_per_m="0.3" ff_pedal_per_mps2="0.1"/>
</aev-vehicle>
