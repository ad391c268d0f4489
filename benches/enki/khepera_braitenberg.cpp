// Enki reference for the `sim_step` benchmark: one Khepera, 20 cylinders in
// a 60 cm walled arena (read from scenarios/khepera_enki_bench.toml as
// "x y r" lines in metres on stdin), a Braitenberg controller, 10 Hz steps.
// Prints robot-steps per second. Built and run by run.sh when libenki-dev is
// installed; nothing in the Rust build depends on it.
#include <enki/PhysicalEngine.h>
#include <enki/robots/khepera/Khepera.h>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>

int main(int argc, char** argv) {
    const long steps = argc > 1 ? std::atol(argv[1]) : 200000;
    Enki::World world(60, 60);  // Enki works in cm
    double x, y, r;
    int n = 0;
    while (std::cin >> x >> y >> r) {
        auto* c = new Enki::PhysicalObject;
        c->setCylindric(r * 100.0, 5, -1);  // static obstacle
        c->pos = Enki::Point(x * 100.0, y * 100.0);
        world.addObject(c);
        ++n;
    }
    auto* k = new Enki::Khepera;
    k->pos = Enki::Point(5, 5);
    world.addObject(k);
    const double base = 4.0;  // cm/s, as our Khepera's cruise speed
    auto t0 = std::chrono::steady_clock::now();
    double sum = 0;
    for (long i = 0; i < steps; ++i) {
        const double l = k->infraredSensor0.getValue() + k->infraredSensor1.getValue() +
                         0.5 * k->infraredSensor2.getValue();
        const double rr = k->infraredSensor5.getValue() + k->infraredSensor4.getValue() +
                          0.5 * k->infraredSensor3.getValue();
        k->leftSpeed = base * (1.0 + 2.0 * (l - rr) / 4000.0);
        k->rightSpeed = base * (1.0 + 2.0 * (rr - l) / 4000.0);
        world.step(0.1);
        sum += k->pos.x;
    }
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("enki: %d obstacles, %ld robot-steps in %.3f s: %.0f robot-steps/s (checksum %.1f)\n",
                n, steps, s, steps / s, sum);
    return 0;
}
