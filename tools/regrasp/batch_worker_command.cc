// regrasp batch-worker SCENE PARTIAL [--method M]: the hidden command a batch starts for each
// scene (app/batch_worker.h defines its arguments, result record and exit statuses; the
// arguments are handed over unparsed so that the protocol is read in one place).
#include <iostream>
#include <string>

#include "commands.h"
#include "regrasp/app/batch_worker.h"

namespace regrasp::cli {

void AddBatchWorkerCommand(CLI::App& app, Commands& out) {
  CLI::App* worker = app.add_subcommand(std::string(app::kBatchWorkerCommand),
                                        "A batch's worker process (started by regrasp batch)");
  worker->group("");  // hidden from --help: not a command for people
  worker->prefix_command();
  out.push_back({worker, [worker] {
                   return app::RunBatchWorker(app::ParseBatchWorkerArguments(worker->remaining()),
                                              std::cout);
                 }});
}

}  // namespace regrasp::cli
