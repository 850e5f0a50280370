<?xml version="1.0" encoding="UTF-8"?>
<!--
  The AEV of Ajao & Sadeeq, "Modeling and Simulation of a Fully Autonomous
  Electric Vehicle (AEV)": Table 2 (body, brakes), Table 3 (motor), section
  "Battery Configuration". Every value the paper does not give is marked
  CHOICE with its reason; docs/reproduction.md discusses the consequences.
-->
<aev-vehicle id="paper-aev">
  <!-- Table 2. f1 = f4 = 0 as the paper states under eq. (9).
       air_density 1.2255 kg/m^3 is what eq. (10)'s constant 21.15 (speed in
       km/h) means: 0.5 * rho / 3.6^2 = 1 / 21.15.
       rotating_mass_factor 1: the paper's eq. (8) has no rotating inertia. -->
  <body mass_kg="1549" wheel_radius_m="0.284" frontal_area_m2="1.87"
        drag_coefficient="0.42" rolling_f0="0.021" rolling_f1="0"
        rolling_f4="0" air_density_kg_m3="1.2255" rotating_mass_factor="1.0"/>

  <!-- Efficiency 0.9: Table 2.
       CHOICE gear_ratio 4.5: the paper gives none. 4.5 puts the motor's
       8000 rpm at 190.2 km/h (8000 rpm * 2 pi / 60 * 0.284 m / 4.5), the
       paper's reported top speed, so it is the ratio the paper's top speed
       implies. It cannot also give 9.5 s to 100 km/h (docs/reproduction.md). -->
  <transmission gear_ratio="4.5" efficiency="0.9"/>

  <!-- Table 3. CHOICE efficiency 0.9: eq. (5) carries an efficiency but the
       paper gives no motor figure; 0.9 is the value the issue's example and
       Table 2's transmission use. Peak envelope 230 N m up to
       75 kW / 230 N m = 3114 rpm, 75 kW from there to 8000 rpm.
       CHOICE regen limits = the motoring peak (the paper gives none). -->
  <motor max_torque_nm="230" rated_torque_nm="95.5" max_power_w="75000"
         rated_power_w="30000" rated_speed_rpm="3000" max_speed_rpm="8000"
         efficiency="0.9" regen_max_torque_nm="230" regen_max_power_w="75000"/>

  <!-- The paper writes "216 kWh". That cannot be: 0.8 * 216 kWh = 172.8 kWh
       over 352 km would be 491 Wh/km, three times what this car needs on
       UDDS (our model: see docs/reproduction.md), and a 216 kWh pack would
       weigh more than the whole 1549 kg car. We read it as 216 Ah.
       CHOICE nominal_voltage 360 V (the paper gives none; a common EV pack
       voltage): 216 Ah * 360 V = 77.8 kWh, 62.2 kWh between SoC 0.9 and 0.1.
       CHOICE internal resistance 0: eq. (3) has Z but the paper gives no
       value; 0 keeps the paper's behaviour (terminal voltage = V_n).
       soc_initial 0.9 and the floor 0.1: section "Range Analysis".
       CHOICE no current limits, coulombic efficiency 1 (the paper's eta of
       eq. (2) is not given). -->
  <battery capacity_ah="216" nominal_voltage_v="360"
           internal_resistance_ohm="0" soc_initial="0.9" soc_min="0.1"
           soc_max="1.0" coulombic_efficiency="1.0"/>

  <!-- Table 2: 800 N friction limit, regenerative braking efficiency 0.5
       (the share of braking energy that reaches the battery as charge).
       CHOICE no low-speed regen fade (the paper has none).
       CHOICE full brake pedal asks for 3 m/s^2 of braking force. -->
  <brakes max_friction_force_n="800" regen_efficiency="0.5" regen="true"
          regen_fade_low_mps="0" regen_fade_high_mps="0"
          full_pedal_decel_mps2="3.0"/>

  <!-- The paper has no accessory load. -->
  <auxiliary power_w="0"/>

  <!-- CHOICE PI gains (eq. (1) gives the form, not the values):
       kp 3 per m/s, so a 1 km/h error asks for 0.83 of full pedal; ki 0.3
       per m removes a steady cruising error within seconds. With them the
       UDDS speed error stays within the paper's 1.5 % for every dt
       from 0.01 to 0.2 s (docs/reproduction.md lists the error
       for other gains). The discrete loop is stable for dt below
       2 / (kp * 3 m/s^2) = 0.22 s; aevsim warns above that. No
       feed-forward: the paper's pure PI. -->
  <driver kp_per_mps="3.0" ki_per_m="0.3" ff_pedal_per_mps2="0"/>
</aev-vehicle>
