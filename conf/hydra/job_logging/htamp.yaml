# htamp's messages (stage starts and ends, the closing summary) go to stdout and to
# htamp.log in the run directory; other libraries speak only to warn. Progress bars
# (tqdm, on a terminal only) go to stderr. `hydra.job_logging.root.level=INFO` shows
# every library's messages too; `hydra/job_logging=disabled` silences htamp.
version: 1
formatters:
  console:
    format: "[%(asctime)s] %(message)s"
    datefmt: "%H:%M:%S"
  file:
    format: "[%(asctime)s][%(name)s][%(levelname)s] - %(message)s"
handlers:
  console:
    class: logging.StreamHandler
    formatter: console
    stream: ext://sys.stdout
  file:
    class: logging.FileHandler
    formatter: file
    filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
root:
  level: WARNING
  handlers: [console, file]
loggers:
  htamp:
    level: INFO
disable_existing_loggers: false
