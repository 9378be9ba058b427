# `decant serve` for the CLI's server test: loopback, a free port, one worker, a bearer token.
listen_address: "127.0.0.1:0"
worker_threads: 1
store_path: ":memory:"
bearer_token: "cli-test-token"
