// `pkbarrier analyze [FILE|-] [-o OUT] [--format json|netcdf|ply|vtk] [--compact] [--quiet]`:
// reads one analysis request (JSON) from FILE, or from stdin when FILE is "-" or absent, runs
// it and writes the result JSON (2-space indent, or compact; one trailing newline) to `out`,
// or to OUT (replaced atomically). With --format netcdf|ply|vtk (a capture_region request;
// -o OUT required) it writes the export of the result instead (api/exports.h); a result whose
// status is not ok writes no file and its JSON goes to `out` (exit 1). On a terminal (stderr is std::cerr and a tty) it shows the progress on `err`
// unless --quiet. Bad input: one line per violation on `err` and an RFC 9457 problem document
// on `out`. Returns an exit code from exit_codes.h.
#ifndef PKBARRIER_SERVER_ANALYZE_COMMAND_H_
#define PKBARRIER_SERVER_ANALYZE_COMMAND_H_

#include <iosfwd>
#include <string>
#include <vector>

namespace pkbarrier::cli {

// `args` are the arguments after "analyze".
int RunAnalyzeCommand(const std::vector<std::string>& args, std::istream& in, std::ostream& out,
                      std::ostream& err);

}  // namespace pkbarrier::cli

#endif  // PKBARRIER_SERVER_ANALYZE_COMMAND_H_
