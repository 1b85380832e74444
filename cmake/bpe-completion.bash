# bash completion of the bpe command (installed as share/bash-completion/completions/bpe;
# in a source tree: source cmake/bpe-completion.bash, then ./bpe <TAB>).
_bpe() {
  local cur prev cmd
  cur="${COMP_WORDS[COMP_CWORD]}"
  prev="${COMP_WORDS[COMP_CWORD-1]}"
  cmd="${COMP_WORDS[1]}"
  local commands="demo test sim run suite bench gen build install package help --version"
  if [ "$COMP_CWORD" -eq 1 ]; then
    COMPREPLY=($(compgen -W "$commands" -- "$cur"))
    return 0
  fi
  local common="--out --time-model --rate --noise --seed --duration --quiet --help --version"
  case "$prev" in
    --time-model) COMPREPLY=($(compgen -W "continuous sampled" -- "$cur")); return 0 ;;
    --noise) COMPREPLY=($(compgen -W "on off" -- "$cur")); return 0 ;;
    --mode)
      local modes="lockstep realtime"
      [ "$cmd" = suite ] && modes="sim $modes"
      COMPREPLY=($(compgen -W "$modes" -- "$cur")); return 0 ;;
    --substrate) COMPREPLY=($(compgen -W "emulated netns" -- "$cur")); return 0 ;;
    --agent-columns) COMPREPLY=($(compgen -W "auto all none" -- "$cur")); return 0 ;;
    --out|--prefix|--bin-dir|--security-dir) COMPREPLY=($(compgen -d -- "$cur")); return 0 ;;
    --config) COMPREPLY=($(compgen -f -X '!*.xml' -- "$cur")); return 0 ;;
    --rate|--seed|--duration|--domain|--partition|--timeout|--dead-timeout|--jobs|--case) return 0 ;;
  esac
  case "$cmd" in
    sim)
      if [[ "$cur" == -* ]]; then
        COMPREPLY=($(compgen -W "$common --agent-columns --threads" -- "$cur"))
      else
        COMPREPLY=($(compgen -f -X '!*.yaml' -- "$cur") $(compgen -d -- "$cur"))
      fi ;;
    run)
      if [[ "$cur" == -* ]]; then
        COMPREPLY=($(compgen -W "$common --mode --substrate --secure --security-dir --config --bin-dir --domain --partition --timeout --dead-timeout" -- "$cur"))
      else
        COMPREPLY=($(compgen -f -X '!*.yaml' -- "$cur") $(compgen -d -- "$cur"))
      fi ;;
    suite)
      if [[ "$cur" == -* ]]; then
        COMPREPLY=($(compgen -W "--out --jobs --mode --case --gnuplot --quiet --help --version" -- "$cur"))
      else
        COMPREPLY=($(compgen -f -X '!*.yaml' -- "$cur") $(compgen -d -- "$cur"))
      fi ;;
    gen)
      [ "$COMP_CWORD" -eq 2 ] && COMPREPLY=($(compgen -W "ring grid" -- "$cur")) ;;
    install)
      COMPREPLY=($(compgen -W "--prefix" -- "$cur")) ;;
    demo)
      COMPREPLY=($(compgen -W "--mode --rate --duration --seed --noise --out" -- "$cur")) ;;
  esac
  return 0
}
complete -o filenames -F _bpe bpe ./bpe
