# Sourced by the setup scripts (after apt_install.sh): `venv_with_requirements LABEL VENV FILE`
# creates the venv VENV when missing (installing Debian's python3-venv if python3 lacks it) and
# installs the pinned requirements of FILE into it, only when they changed since the last run
# (a stamp in the venv holds the file's content).
venv_with_requirements() {
    local label="$1" venv="$2" requirements="$3"
    if [ ! -x "$venv/bin/python" ]; then
        echo "$label: creating $venv"
        if ! python3 -m venv "$venv"; then
            # Debian's python3 ships venv/ensurepip separately.
            rm -rf "$venv"
            echo "$label: installing python3-venv"
            apt_install python3-venv
            python3 -m venv "$venv"
        fi
    fi
    local stamp="$venv/.requirements-installed"
    if [ ! -f "$stamp" ] || ! cmp -s "$requirements" "$stamp"; then
        echo "$label: installing $(tr '\n' ' ' < "$requirements")"
        "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$requirements"
        cp "$requirements" "$stamp"
    fi
}
