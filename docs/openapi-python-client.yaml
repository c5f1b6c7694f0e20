# Configuration for openapi-python-client against this service:
#   openapi-python-client generate --url http://127.0.0.1:8000/openapi.json \
#       --config docs/openapi-python-client.yaml --meta none --output-path catapult_client
# The generator reads only JSON, application/octet-stream and text/* bodies; the service's SVG plots
# (image/svg+xml) are text, so they are read as text (a str).
project_name_override: catapult-client
package_name_override: catapult_client
content_type_overrides:
  image/svg+xml: text/plain
post_hooks: []
