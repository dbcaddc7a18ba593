# `wetexplorer db migrate`, `export` and `db backup` through their real
# interface on a fresh database: an empty selection exits 0 with a
# header-only CSV and says so; an unknown run, a bad time, an unknown format
# and a file that is not ours exit 2 naming what was wrong; the backup is a
# database the exporter reads. Run by ctest with -DBIN and -DDIR.
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE "${DIR}")
file(MAKE_DIRECTORY "${DIR}")
# A zero-length file is an empty SQLite database.
file(WRITE "${DIR}/w.db" "")

function(expect code pattern)
  execute_process(COMMAND "${BIN}" ${ARGN} RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(NOT rc EQUAL ${code} OR NOT err MATCHES "${pattern}")
    message(FATAL_ERROR "wetexplorer ${ARGN}: exit ${rc} (expected ${code}), stderr '${err}' "
                        "(expected to match '${pattern}')")
  endif()
endfunction()

expect(2 "not a WetExplorer database" export --db "${DIR}/w.db" --format csv -o "${DIR}/x.csv")
expect(0 "schema version 0 -> [0-9]+" db migrate --db "${DIR}/w.db")
expect(0 "nothing matches the selection" export --db "${DIR}/w.db" --format fluxes-csv
       -o "${DIR}/fluxes.csv")
file(READ "${DIR}/fluxes.csv" text)
if(NOT text MATCHES "^visit,run,site,ring,[^\n]*LM.flux,LM.SE,[^\n]*\n$")
  message(FATAL_ERROR "an empty flux export is not the header alone: '${text}'")
endif()
expect(2 "no run with id 7" export --db "${DIR}/w.db" --format csv --run 7 -o "${DIR}/x.csv")
expect(2 "--from: not an ISO 8601 time \\(got 'noon'" export --db "${DIR}/w.db" --format csv
       --from noon -o "${DIR}/x.csv")
expect(2 "--format must be csv, fluxes-csv, geojson or json \\(got 'xlsx'\\)" export
       --db "${DIR}/w.db" --format xlsx -o "${DIR}/x.csv")
expect(2 "no such database file" export --db "${DIR}/missing.db" --format csv -o "${DIR}/x.csv")
if(EXISTS "${DIR}/x.csv" OR EXISTS "${DIR}/x.csv.part")
  message(FATAL_ERROR "a refused export left a file behind")
endif()
expect(0 "pages" db backup --db "${DIR}/w.db" -o "${DIR}/copy.db")
expect(0 "nothing matches" export --db "${DIR}/copy.db" --format geojson -o "${DIR}/rings.geojson")
file(READ "${DIR}/rings.geojson" geojson)
string(JSON type GET "${geojson}" type)
string(JSON n LENGTH "${geojson}" features)
if(NOT type STREQUAL "FeatureCollection" OR NOT n EQUAL 0)
  message(FATAL_ERROR "an empty GeoJSON export: '${geojson}'")
endif()
