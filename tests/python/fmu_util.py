"""A thin co-simulation master over fmpy's FMU2Slave for the tests."""

import shutil

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE


class Slave:
    """One instance of an FMU: variables by name, an optional message log,
    and with `calls` a list that gets every FMI call and its status as fmpy
    prints them."""

    def __init__(self, path, name="instance", guid=None, start=None, log=None, logging_on=False, calls=None):
        self.md = read_model_description(str(path))
        self.dir = extract(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.type = {v.name: v.type for v in self.md.modelVariables}
        self.messages = log if log is not None else []
        self.fmu = FMU2Slave(
            guid=guid or self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
            fmiCallLogger=None if calls is None else calls.append,
        )
        self._cb = fmi2CallbackFunctions()

        def logger(env, instance, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self._logger = fmi2CallbackLoggerTYPE(logger)
        self._cb.logger = self._logger
        self.fmu.instantiate(callbacks=self._cb, loggingOn=logging_on)
        self.t = 0.0
        self.start = start or {}

    def init(self):
        self.fmu.setupExperiment(startTime=0.0)
        for k, v in self.start.items():
            self.set(k, v)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        return self

    def set(self, name, value):
        vr = [self.vr[name]]
        ty = self.type[name]
        if ty == "Real":
            self.fmu.setReal(vr, [float(value)])
        elif ty == "Integer":
            self.fmu.setInteger(vr, [int(value)])
        elif ty == "Boolean":
            self.fmu.setBoolean(vr, [bool(value)])
        else:
            self.fmu.setString(vr, [str(value)])

    def get(self, name):
        vr = [self.vr[name]]
        ty = self.type[name]
        if ty == "Real":
            return self.fmu.getReal(vr)[0]
        if ty == "Integer":
            return self.fmu.getInteger(vr)[0]
        if ty == "Boolean":
            return bool(self.fmu.getBoolean(vr)[0])
        return self.fmu.getString(vr)[0].decode()

    def get_reals(self, names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def set_reals(self, names, values):
        self.fmu.setReal([self.vr[n] for n in names], [float(v) for v in values])

    def step(self, h=0.1):
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def close(self):
        try:
            self.fmu.terminate()
        except Exception:
            pass
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def names(prefix, n):
    return [f"{prefix}[{i + 1}]" for i in range(n)]
