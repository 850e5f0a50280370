<?xml version="1.0" encoding="UTF-8"?>
<!--
  tiny-battery-aev: a 0.3 Ah pack (108 Wh at 360 V), so that it empties within a trip.
  A test fixture for tests/test_sumo.sh: vehicles/paper-aev.xml with capacity_ah 0.3
  (soc_initial 0.9, soc_min 0.1 as in the paper vehicle).
  Everything else is the paper vehicle's.
-->
<aev-vehicle id="tiny-battery-aev">
  <body mass_kg="1549" wheel_radius_m="0.284" frontal_area_m2="1.87"
        drag_coefficient="0.42" rolling_f0="0.021" rolling_f1="0"
        rolling_f4="0" air_density_kg_m3="1.2255" rotating_mass_factor="1.0"/>
  <transmission gear_ratio="4.5" efficiency="0.9"/>
  <motor max_torque_nm="230" rated_torque_nm="95.5" max_power_w="75000"
         rated_power_w="30000" rated_speed_rpm="3000" max_speed_rpm="8000"
         efficiency="0.9" regen_max_torque_nm="230" regen_max_power_w="75000"/>
  <battery capacity_ah="0.3" nominal_voltage_v="360"
           internal_resistance_ohm="0" soc_initial="0.9" soc_min="0.1"
           soc_max="1.0" coulombic_efficiency="1.0"/>
  <brakes max_friction_force_n="800" regen_efficiency="0.5" regen="true"
          regen_fade_low_mps="0" regen_fade_high_mps="0"
          full_pedal_decel_mps2="3.0"/>
  <auxiliary power_w="0"/>
  <driver kp_per_mps="3.0" ki_per_m="0.3" ff_pedal_per_mps2="0"/>
</aev-vehicle>
