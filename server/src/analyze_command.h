// `pkbarrier analyze [FILE|-]`: reads one analysis request (JSON) from FILE, or from stdin
// when FILE is "-" or absent, runs it and writes the result JSON (2-space indent, one
// trailing newline) to `out`. Bad input: one line per violation on `err` and an RFC 9457
// problem document on `out`. Returns an exit code from exit_codes.h.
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
