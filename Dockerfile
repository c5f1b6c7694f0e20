# Bungee catapult sizing service.
#   docker build -t catapult .
#   docker run --rm -v catapult-data:/data catapult python -m app keys create --role admin --name ops
#   docker run -p 8000:8000 -v catapult-data:/data catapult
# It listens on 0.0.0.0, so it refuses to start until an API key exists: the first
# command makes the first admin key (printed once) in the volume's database.
# The SQLite database lives in the /data volume; set DATABASE_URL for PostgreSQL
# (postgresql+psycopg://user:password@host/db). `python -m app` upgrades the
# schema (Alembic) and then serves with uvicorn.
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

WORKDIR /srv/catapult

# Dependencies and the packages (app with the migrations as app.migrations, solver, catalog with its data
# files): setup.py maps migrations/ into the package, so the installed service needs nothing else.
COPY pyproject.toml setup.py README.md alembic.ini ./
COPY app ./app
COPY solver ./solver
COPY catalog ./catalog
COPY migrations ./migrations
RUN pip install .

RUN useradd --system --uid 10001 --no-create-home --home-dir /nonexistent catapult \
    && mkdir -p /data \
    && chown catapult /data

USER catapult

ENV DATABASE_URL=sqlite:////data/catapult.sqlite3 \
    HOST=0.0.0.0 \
    PORT=8000 \
    CATAPULT_WORKER_PROCESSES=2 \
    MPLCONFIGDIR=/tmp/matplotlib

VOLUME ["/data"]
EXPOSE 8000

HEALTHCHECK --interval=30s --timeout=5s --start-period=60s --retries=3 \
    CMD ["python", "-c", "import sys, urllib.request; sys.exit(urllib.request.urlopen('http://127.0.0.1:8000/health', timeout=4).status != 200)"]

CMD ["python", "-m", "app"]
