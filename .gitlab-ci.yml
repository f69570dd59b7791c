# Build, test and a reduced paper reproduction on Debian 12 (.ci/run); the HTML report
# (out/ci/index.html with its figures, frames, videos and the test log) is kept as the
# job's artifact, also when a test fails.
ci:
  image: debian:12
  timeout: 90m
  before_script:
    - apt-get update -qq && apt-get install -y -qq --no-install-recommends git ca-certificates make
  script:
    - .ci/run
  artifacts:
    when: always
    name: "fasp-report-$CI_COMMIT_SHORT_SHA"
    paths:
      - out/ci/
    expire_in: 30 days
