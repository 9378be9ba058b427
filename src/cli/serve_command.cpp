// `decant serve`: the planning server until SIGINT or SIGTERM, then a clean shutdown (running
// queries are cancelled and answered, the store is closed).

#include "commands.hpp"
#include "option_checks.hpp"

#include "decant/core/error.hpp"
#include "decant/service/planning_server.hpp"
#include "decant/service/service_config.hpp"
#include "decant/sim_service/kinematic_pour_simulator.hpp"

#include <CLI/CLI.hpp>

#include <csignal>
#include <iostream>
#include <memory>
#include <pthread.h>
#include <thread>

namespace decant::cli {
namespace {

/// True when a listen address ("host:port") binds a loopback interface only.
bool isLoopback(const std::string& address) {
  const std::string host = address.substr(0, address.rfind(':'));
  return host == "localhost" || host.rfind("127.", 0) == 0 || host == "[::1]" || host == "::1";
}

}  // namespace

CLI::App* addServeCommand(CLI::App& app, ServeSettings& settings) {
  CLI::App* serve = app.add_subcommand(
      "serve", "the gRPC planning service (docs/service.md); loopback only unless configured");
  serve->add_option("--config", settings.config, "the service's YAML configuration (docs/service.md)")->type_name("FILE");
  serve->add_option("--listen", settings.listen, "the address to listen on (default 127.0.0.1:50051; port 0: any free one)")
      ->type_name("HOST:PORT");
  serve->add_option("--store", settings.store, "the experience store's SQLite file (default decant_store.sqlite)")->type_name("FILE");
  serve->add_option("--workers", settings.workers, "planning queries at once (0: the machine's cores)")
      ->type_name("N")->transform(integer());
  serve->footer("Options given here override the --config file's.");
  return serve;
}

int runServe(const ServeSettings& settings) {
  ServiceConfig config;
  if (!settings.config.empty()) config = loadServiceConfig(settings.config);
  // Options given on the command line override the file.
  if (!settings.listen.empty()) config.listen_address = settings.listen;
  if (!settings.store.empty()) config.store_path = settings.store;
  if (settings.workers) config.worker_threads = *settings.workers;

  // Block the stop signals in every thread; one thread waits for them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  applyServerMemoryPolicy();
  PlanningServer server(config, std::make_shared<KinematicPourSimulator>());
  std::cout << "decant serve: listening on " << server.address() << " with " << server.engine().workerThreads()
            << " planning workers; store " << config.store_path
            << (config.bearer_token.empty() ? "" : "; bearer token required")
            << (config.tls_certificate_file.empty() ? "" : "; TLS") << std::endl;
  if (!isLoopback(config.listen_address) && (config.tls_certificate_file.empty() || config.bearer_token.empty()))
    std::cerr << "decant serve: warning: " << config.listen_address
              << " is reachable beyond this machine without both TLS and a bearer token (docs/service.md)" << std::endl;
  std::thread stopper([&] {
    int signal = 0;
    sigwait(&stop_signals, &signal);
    std::cout << "decant serve: " << (signal == SIGINT ? "SIGINT" : "SIGTERM") << ", shutting down" << std::endl;
    server.shutdown();
  });
  server.wait();
  stopper.join();
  std::cout << "decant serve: stopped" << std::endl;
  return 0;
}

}  // namespace decant::cli
