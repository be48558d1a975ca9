<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="PointMassImpact" guid="{68e22f79-9fba-e22e-93b0-b395396dc42f}" description="Impact of a point mass on a rough plane: normal and tangential spring-dashpots with a friction cap (Nishimura, tangential damping for point-mass rockfall analysis)" author="PointMassImpact developers" version="0.1.0" generationTool="PointMassImpact 0.1.0 (Rust)" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="PointMassImpact" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="TangentialDamping">
      <Enumeration>
        <Item name="given" value="1" description="use zeta_t"/>
        <Item name="equal_to_normal" value="2" description="zeta_t = zeta_n, the usual DEM default"/>
        <Item name="target_R_et" value="3" description="zeta_t solved from eq. (19) for R_et = R_et_target"/>
        <Item name="rigid_body_per_impact" value="4" description="at each touch-down, target the rigid-body R_et of eq. (7), clamped at 0"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="TargetUnreachable">
      <Enumeration>
        <Item name="refuse" value="1" description="no zeta_t gives the target: target_R_et (stick) fails at initialization; with target_model = with_cap the step of the impact is discarded (rigid_body_per_impact with the stick model takes the nearest)"/>
        <Item name="nearest" value="2" description="take the reachable R_et nearest the target, zeta_t in [0.01, 0.99] (never an undamped spring); target_status says which end"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="TargetModel">
      <Enumeration>
        <Item name="stick" value="1" description="eq. (19): the contact sticks throughout (rule 3 solved once at initialization)"/>
        <Item name="with_cap" value="2" description="the impact as integrated, friction cap included: zeta_t solved at each touch-down (rules 3 and 4)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Separation">
      <Enumeration>
        <Item name="overlap" value="1" description="contact ends when x3 returns to 0 (the paper's criterion)"/>
        <Item name="force" value="2" description="contact ends when the normal force reaches zero; never tensile"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="NormalDamping">
      <Enumeration>
        <Item name="restitution" value="1" description="eta_n such that the impact achieves R_en under the separation rule in use"/>
        <Item name="eq1" value="2" description="eta_n from eq. (1) whatever the separation rule, as DEM codes derive it"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Integrator">
      <Enumeration>
        <Item name="exact" value="1" description="closed-form phases, events located to machine precision"/>
        <Item name="central_difference" value="2" description="DEM central difference with step dt_explicit, events at step ends"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="TargetStatus">
      <Enumeration>
        <Item name="not_applicable" value="1" description="rules given and equal_to_normal; a per-impact rule before its first touch-down"/>
        <Item name="reached" value="2" description="the target model's solve reached the target (under stick, eq. (19)'s: an impact that slides takes off otherwise)"/>
        <Item name="nearest_below" value="3" description="target below the reachable range: its minimum taken (target_unreachable = nearest)"/>
        <Item name="nearest_above" value="4" description="target above the reachable range: its maximum taken (target_unreachable = nearest)"/>
        <Item name="no_takeoff" value="5" description="target_model = with_cap: the contact does not end within 8 t_c (a mass coming to rest); the stick model's zeta_t kept"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="touch-down, stick/slip, separation and per-impact damping choices, with time and values"/>
    <Category name="logStatusWarning" description="messages of calls that return fmi2Warning"/>
    <Category name="logStatusError" description="messages of calls that return fmi2Error, fmi2Discard or fmi2Fatal"/>
    <Category name="logAll" description="every call into the FMU"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="0.01" stepSize="0.0001"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" description="simulation time (s)" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="m" valueReference="1" description="mass of the point (kg), &gt; 0" causality="parameter" variability="fixed">
      <Real unit="kg" min="0" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="k_n" valueReference="2" description="normal spring stiffness (N/m), &gt; 0" causality="parameter" variability="fixed">
      <Real unit="N/m" min="0" start="1000000"/>
    </ScalarVariable>
    <ScalarVariable name="k_t" valueReference="3" description="tangential spring stiffness (N/m), &gt; 0" causality="parameter" variability="fixed">
      <Real unit="N/m" min="0" start="1000000"/>
    </ScalarVariable>
    <ScalarVariable name="R_en" valueReference="4" description="normal restitution coefficient, in (0, 1] (under separation = force with normal_damping = restitution: (0.135335, 1]); the restitution the impact achieves" causality="parameter" variability="fixed">
      <Real unit="1" min="0" max="1" start="0.02837544174570507"/>
    </ScalarVariable>
    <ScalarVariable name="zeta_t" valueReference="5" description="tangential damping ratio, in [0, 1) (rule given; preferred root for the target rules)" causality="parameter" variability="fixed">
      <Real unit="1" min="0" max="1" start="0.15"/>
    </ScalarVariable>
    <ScalarVariable name="tangential_damping" valueReference="6" description="rule choosing the tangential damping ratio" causality="parameter" variability="fixed">
      <Enumeration declaredType="TangentialDamping" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="R_et_target" valueReference="7" description="target sticking R_et for rule target_R_et, in [-1, 1]" causality="parameter" variability="fixed">
      <Real unit="1" min="-1" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="target_unreachable" valueReference="15" description="what rules target_R_et and rigid_body_per_impact do where no zeta_t gives their target" causality="parameter" variability="fixed">
      <Enumeration declaredType="TargetUnreachable" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="target_model" valueReference="16" description="which contact rules target_R_et and rigid_body_per_impact solve zeta_t for" causality="parameter" variability="fixed">
      <Enumeration declaredType="TargetModel" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="phi" valueReference="8" description="friction angle, mu = tan(phi); pi/2 means no sliding" causality="parameter" variability="fixed">
      <Real unit="rad" displayUnit="deg" min="0" max="1.5707963267948966" start="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="9" description="gravity (m/s2), &gt;= 0" causality="parameter" variability="fixed">
      <Real unit="m/s2" min="0" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="10" description="slope of the plane; x1 points downhill, gravity is (g sin theta, -g cos theta)" causality="parameter" variability="fixed">
      <Real unit="rad" displayUnit="deg" min="-1.5707963267948966" max="1.5707963267948966" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="separation" valueReference="11" description="when a contact ends" causality="parameter" variability="fixed">
      <Enumeration declaredType="Separation" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="normal_damping" valueReference="69" description="how eta_n follows from R_en (differs under separation = force only)" causality="parameter" variability="fixed">
      <Enumeration declaredType="NormalDamping" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="integrator" valueReference="12" description="time integrator" causality="parameter" variability="fixed">
      <Enumeration declaredType="Integrator" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="dt_explicit" valueReference="13" description="step of the central-difference integrator; 0 means pi/(50 omega_dn) (t_c/50 at the overlap end)" causality="parameter" variability="fixed">
      <Real unit="s" min="0" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="early_return_at_stick_slip" valueReference="14" description="FMI 3.0 early return (earlyReturnAllowed): also return from fmi3DoStep at stick/slip changes, not only at touch-downs and separations; no effect in FMI 2.0" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="x1" valueReference="20" description="position along the plane (downhill)" causality="output" variability="continuous" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="x3" valueReference="21" description="position along the plane's outward normal; &lt; 0 is penetration" causality="output" variability="continuous" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="v1" valueReference="22" description="velocity along the plane" causality="output" variability="continuous" initial="exact">
      <Real unit="m/s" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="v3" valueReference="23" description="velocity along the normal" causality="output" variability="continuous" initial="exact">
      <Real unit="m/s" start="-8.660254037844386"/>
    </ScalarVariable>
    <ScalarVariable name="F1_ext" valueReference="30" description="external force on the mass along x1 (N), held constant over a step" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="F3_ext" valueReference="31" description="external force on the mass along x3 (N), held constant over a step" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="contact" valueReference="40" description="the mass is in contact with the plane" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="sliding" valueReference="41" description="the tangential spring slips at the friction cap (condition A)" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="F_n" valueReference="42" description="normal contact force on the mass (+x3)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="F_t" valueReference="43" description="tangential contact force on the mass (+x1)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="e_n" valueReference="44" description="normal spring force on the mass (+x3)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="d_n" valueReference="45" description="normal dashpot force on the mass (+x3)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="e_t" valueReference="46" description="tangential spring force on the mass (+x1)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="d_t" valueReference="47" description="tangential dashpot force on the mass (+x1)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="n_impacts" valueReference="48" description="completed contacts" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="R_en_last" valueReference="49" description="last impact's normal ratio -v3_out/v3_in" causality="output" variability="discrete" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="R_et_last" valueReference="50" description="last impact's tangential ratio v1_out/v1_in (&lt; 0: rebound toward the incident side)" causality="output" variability="discrete" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="alpha_1_last" valueReference="51" description="last impact's incidence angle from the normal" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="alpha_2_last" valueReference="52" description="last impact's reflection angle from the normal (&lt; 0: toward the incident side)" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="t_c_last" valueReference="53" description="last impact's contact duration" causality="output" variability="discrete" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="E_dissipated" valueReference="54" description="mechanical energy dissipated since the start (external work accounted for)" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="zeta_t_impact" valueReference="55" description="tangential damping ratio in use (changes per impact under rule rigid_body_per_impact, and target_R_et with target_model = with_cap)" causality="output" variability="discrete" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="target_status" valueReference="57" description="how the target rule's last choice of zeta_t went (at initialization for target_R_et with the stick model, else at each touch-down)" causality="output" variability="discrete" initial="calculated">
      <Enumeration declaredType="TargetStatus"/>
    </ScalarVariable>
    <ScalarVariable name="phase" valueReference="56" description="flight, stick, slip or at_cap (stick with the spring held at the friction cap)" causality="output" variability="discrete" initial="calculated">
      <String/>
    </ScalarVariable>
    <ScalarVariable name="zeta_n" valueReference="60" description="normal damping ratio from R_en: eq. (1)/(15), or the force-zero restitution inverted (separation = force, normal_damping = restitution)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="zeta_t_used" valueReference="61" description="tangential damping ratio chosen by the rule at initialization" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="eta_n" valueReference="62" description="normal damping coefficient, eq. (1)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="N.s/m"/>
    </ScalarVariable>
    <ScalarVariable name="eta_t" valueReference="63" description="tangential damping coefficient zeta_t_used * 2 sqrt(m k_t)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="N.s/m"/>
    </ScalarVariable>
    <ScalarVariable name="t_c" valueReference="64" description="contact time of an impact without gravity: pi/omega_dn (eq. 12) under overlap, omega_dn t_f/omega_dn at the force-zero end" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="w" valueReference="65" description="frequency ratio w = omega_dt t_c/pi (omega_dt/omega_dn under overlap)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="R_et_stick" valueReference="66" description="sticking tangential ratio of eq. (19) at the end of contact in use" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="f_22" valueReference="67" description="f(zeta_n, zeta_t) of eq. (22) with w = omega_dt t_c/pi; its limit +inf at zeta_t = 0 is given as the largest double" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="region" valueReference="68" description="region of w: 1-4 for (a)-(d) of eq. (21), 5 for w &gt;= 2" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Integer/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
