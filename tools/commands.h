// SPDX-License-Identifier: Apache-2.0
//
// commands.h — the `tessera` subcommands, one file each (render_command.cpp, ...).
// Each takes the arguments after the subcommand name and returns the process exit code:
// 0 success, 1 a failed check (validate, compare), 2 bad usage or input.
#pragma once

namespace tessera::tools {

int renderCommand(int argc, char** argv);    // tessera render [SCENE] -o OUT.{exr,png,ppm}
int infoCommand(int argc, char** argv);      // tessera info SCENE
int validateCommand(int argc, char** argv);  // tessera validate SCENE [--diff OUT.png] [--json]
int compareCommand(int argc, char** argv);   // tessera compare A.exr B.exr
int benchCommand(int argc, char** argv);     // tessera bench SCENE... [--frames N] [--json OUT]

}  // namespace tessera::tools
