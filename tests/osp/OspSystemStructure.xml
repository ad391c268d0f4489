<?xml version="1.0" encoding="utf-8"?>
<!-- The operant closed loop for libcosim (Open Simulation Platform): the
     Khepera controller FMU drives the arena FMU, whose sensors feed it back.
     FMUs from `cargo xtask fmu` (dist/). -->
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
    <StartTime>0.0</StartTime>
    <BaseStepSize>0.1</BaseStepSize>
    <Algorithm>fixedStep</Algorithm>
    <Simulators>
        <Simulator name="controller" source="../../dist/OperantControllerKhepera.fmu" stepSize="0.1"/>
        <Simulator name="arena" source="../../dist/OperantArenaKhepera.fmu" stepSize="0.1">
            <InitialValues>
                <InitialValue variable="seed">
                    <Integer value="3"/>
                </InitialValue>
            </InitialValues>
        </Simulator>
    </Simulators>
    <Connections>
        <VariableConnection>
            <Variable simulator="arena" name="proximity[1]"/>
            <Variable simulator="controller" name="proximity[1]"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="arena" name="proximity[2]"/>
            <Variable simulator="controller" name="proximity[2]"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="arena" name="proximity[3]"/>
            <Variable simulator="controller" name="proximity[3]"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="arena" name="proximity[4]"/>
            <Variable simulator="controller" name="proximity[4]"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="arena" name="proximity[5]"/>
            <Variable simulator="controller" name="proximity[5]"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="arena" name="proximity[6]"/>
            <Variable simulator="controller" name="proximity[6]"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="arena" name="proximity[7]"/>
            <Variable simulator="controller" name="proximity[7]"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="arena" name="proximity[8]"/>
            <Variable simulator="controller" name="proximity[8]"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="arena" name="light[1]"/>
            <Variable simulator="controller" name="light[1]"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="arena" name="light[2]"/>
            <Variable simulator="controller" name="light[2]"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="arena" name="light[3]"/>
            <Variable simulator="controller" name="light[3]"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="arena" name="light[4]"/>
            <Variable simulator="controller" name="light[4]"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="arena" name="light[5]"/>
            <Variable simulator="controller" name="light[5]"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="arena" name="light[6]"/>
            <Variable simulator="controller" name="light[6]"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="arena" name="light[7]"/>
            <Variable simulator="controller" name="light[7]"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="arena" name="light[8]"/>
            <Variable simulator="controller" name="light[8]"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="arena" name="collision"/>
            <Variable simulator="controller" name="collision"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="controller" name="wheel_left"/>
            <Variable simulator="arena" name="wheel_left"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="controller" name="wheel_right"/>
            <Variable simulator="arena" name="wheel_right"/>
        </VariableConnection>
    </Connections>
</OspSystemStructure>
