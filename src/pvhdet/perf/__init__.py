"""Speed and memory benchmarks (``pvhdet bench``): timed cases on the real Wildtrack rig at the CPU
and paper scales, the detector's stages against their floors, and the machine's measured rates."""
